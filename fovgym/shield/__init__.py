"""View shield: a backup-policy safety filter that keeps every feature point in view around
any policy, for the tracker head within its speed limits and under either visibility model.

Plan. Before each step the shield rolls the robot out in the motion model
(:mod:`fovgym.shield.rollout`, batched): the candidate action for one step, then the
*backup* for ``backup_steps`` steps: base commands (0, 0), so the robot brakes to rest,
while the best-view tracker drives the head at no more than ``max_pan_rate`` /
``max_tilt_rate``. Every step is the native batched env's own step (motion model, tracker
on the layout's best-view field, head joint limits), and the view is measured as the env
measures it: every feature point projected from the predicted pose and, under the camera
model (v1 ids), detectable on the layout's detectability grid (one-sided plates, view
angle, shadows of boxes and plates). A plan is *safe* when on every one of its steps
every point is at least ``angle_margin`` inside the image (in px: the angle times the
focal length and the stretch at the image edge), every point is detectable
from the predicted position and from 8 positions ``position_margin`` m around it (camera
model), the robot's footprint touches no obstacle grown by ``clearance`` m (the batched
env's contact test, :mod:`fovgym.envs.contact`: a collision ends the episode and pushes
PyBullet's robot off any prediction) and its position stays inside the workspace shrunk by
``clearance`` (leaving it ends the episode too), and its last step is *settled*: base at
rest, head on the tracker's target without a clipped rate. The policy's action passes when
its plan is safe; otherwise it is replaced by the closest candidate with a safe plan
(distance in the normalised action space, the yaw-rate change weighted by
``omega_weight``) among the policy's action with v scaled by
0.75, 0.5, 0.25, 0 and a ``v_levels`` x ``omega_levels`` grid that includes the backup
(0, 0) itself. When none is safe (the state was not in the safe set, e.g. a start whose
view at rest has less margin than that), the candidate whose plan has the largest
smallest margin is taken (``LEVEL_BEST_EFFORT``).

Why it holds for any policy (in the motion model). Let the state at t have a safe plan P_t
(the action applied at t, then the backup). After the step the state is P_t's first
state; the candidate (0, 0) from there is P_t's own continuation: its first
``backup_steps`` states are P_t's remaining ones, and its last repeats P_t's settled end
state (at rest the tracker's target does not move, so the state is a fixed point of the
backup). So that plan is safe too, the candidate set always holds a safe action, and by
induction every step the shield lets happen keeps every point in view with at least
``angle_margin``, touches no obstacle and stays in the workspace, whatever the policy asks,
from any start whose view at rest is safe (the robot starts at rest with the head on the
best view). The rollouts are the batched
env's step itself, so on the batched env this is exact (tested over random and
adversarial actions, ``tests/shield/``). Head-driving policies (FovNavPanTilt-v*) are
covered too: the policy's own step uses its head rates, and a replacement hands the head
back to the tracker (``action.head: agent``: the tracker's rates as the head action;
``residual``: 0).

Model mismatch. In PyBullet the next state differs from the predicted one by the motion
model's error, so the induction restarts each step from a state near P_t's first state,
not on it. Measured one step ahead under shielded random actions (4,114 steps, v0
paper_sim, v1 occluded_corridor and v1 random layouts): the predicted smallest margin
differs from PyBullet's by 0.004 px in the median and 0.18 px at the 99th percentile, but
by up to 7 px when the base reverses a slow spin at standstill (the base then turns up to
6-16 mrad further than the model says; position errors stay below 0.1 mm). The margins
cover that: ``angle_margin`` (15 mrad: 17 px on paper_sim's 1024 px camera, 11 px on
640 px ones) for the image, ``position_margin`` (3 cm, over the detectability grid's
2.5 cm cells) for the camera model. So in PyBullet the claim is measured, not proven
(``docs/agents.md``, the shield section); ``clearance`` (2 cm) covers the difference between
the contact test's rectangles and PyBullet's shapes. What the shield knows nothing of:
progress to the goal (it can stall a policy).

``info["shield"]`` is 1.0 on a step whose action the shield replaced, else 0.0. Every
wrapper goes through :class:`Shield`; they differ only in their env's API:
:class:`RNAShield` (one PyBullet env), :class:`RNAShieldVector` (the native batched env,
every sub-env in one array decision), and in :mod:`fovgym.rl` the SB3 ``VecEnvWrapper``
of training and the shielded policies of ``fovgym eval shielded:SPEC``.
"""

from fovgym.core.deprecation import renamed
from fovgym.shield.core import ShieldCore, ShieldResult
from fovgym.shield.envs import EnvReader, motion_of, require_fovgym_env
from fovgym.shield.rollout import RobotStates, ViewModel, rollout, steps_to_stop
from fovgym.shield.settings import LEVEL_BEST_EFFORT, LEVEL_PASSED, LEVEL_REPLACED, ShieldConfig
from fovgym.shield.wrappers import RNAShield, RNAShieldVector, Shield, ShieldCounts, shield_batch

__all__ = ["LEVEL_BEST_EFFORT", "LEVEL_PASSED", "LEVEL_REPLACED", "EnvReader", "RNAShield", "RNAShieldVector",
           "RobotStates", "Shield", "ShieldCore", "ShieldCounts", "ShieldResult", "ShieldConfig", "ViewModel",
           "motion_of", "require_fovgym_env", "rollout", "shield_batch", "steps_to_stop"]

__getattr__ = renamed(__name__, {'ShieldSettings': 'ShieldConfig'})
"""The 0.1 names, with a warning (:mod:`fovgym.core.deprecation`)."""
