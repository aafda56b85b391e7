"""Tests of the batched motion model (fovgym.sim.motion): unit tests of the model, and the real
PyBullet World against the model on the same command sequences (open loop, 200 steps)."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

import fovgym
from fovgym.geometry.rna import analytic_rna
from fovgym.layouts import random_scenario
from fovgym.sim import World, WorldConfig
from fovgym.sim import motion as mo
from fovgym.testing.drift import Drift, drive, random_commands

ENV_PHYSICS_HZ = 60        # FovNav's default world.physics_hz (fovgym/envs/config.py)
STEPS = 200
MAX_POSITION_ERROR = 0.05  # m, issue #11 item 2
MAX_YAW_ERROR = 0.05       # rad
# the head joints follow their rate commands through PyBullet's velocity motors, which lag
# the command slightly after a rate reversal: <= 2 mrad here at 20 solver iterations (6 mrad
# at 10)
MAX_HEAD_ERROR = 0.01      # rad
MAX_CENTRE_ERROR = 2e-3    # m, optical centre vs the ideal mount (the base does not pitch)


@pytest.fixture(scope="module", autouse=True)
def _private_cache(tmp_path_factory):
    """Generated URDFs and textures go to a temporary cache, not ~/.cache."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("FOVGYM_CACHE", str(tmp_path_factory.mktemp("fovgym-cache")))
        yield


def _params(**world) -> mo.MotionConfig:
    return mo.MotionConfig.from_world_config(WorldConfig(**world))


def _zeros(n: int):
    return tuple(np.zeros(n) for _ in range(5))


# ------------------------------------------------------------------------------ model alone
def test_parameters_match_the_pybullet_robot():
    """The effective mass, yaw inertia and centre-of-mass offset are those PyBullet uses."""
    cfg = WorldConfig(physics_hz=ENV_PHYSICS_HZ)
    par = mo.MotionConfig.from_world_config(cfg)
    with World("paper_sim", cfg) as w:
        w.reset(0.0, 0.0, 0.0, 0.0, 0.0)               # reference point at the origin, heading +x
        cid, rid = w.client, w.robot_id
        links = range(-1, p.getNumJoints(rid, physicsClientId=cid))
        info = {j: p.getDynamicsInfo(rid, j, physicsClientId=cid) for j in links}
        spin = sum(info[j][2][1] for j in w._joints[:2]) / cfg.wheel_radius ** 2
        assert par.mass == pytest.approx(sum(d[0] for d in info.values()) + spin, rel=1e-9)
        assert par.base_mass == pytest.approx(info[-1][0])
        assert par.com_offset == pytest.approx(info[-1][3][0])
        # yaw inertia about the reference point: parallel axis for every link, plus the wheels' spin
        yaw = info[-1][2][2] + info[-1][0] * (info[-1][3][0] ** 2 + info[-1][3][1] ** 2)
        for j in links[1:]:
            x, y = p.getLinkState(rid, j, physicsClientId=cid)[0][:2]     # the link's centre of mass
            yaw += info[j][2][2] + info[j][0] * (x * x + y * y)
        yaw += spin * (cfg.track / 2) ** 2
        assert par.yaw_inertia == pytest.approx(yaw, rel=1e-9)
    assert par.substeps == cfg.substeps and par.physics_dt == pytest.approx(1 / ENV_PHYSICS_HZ)
    assert par.wheel_force == pytest.approx(cfg.wheel_torque / cfg.wheel_radius)


@pytest.mark.parametrize("integration", ["pybullet", "arc"])
def test_straight_line_ramps_at_the_torque_limit(integration):
    par = mo.MotionConfig.from_world_config(WorldConfig(physics_hz=ENV_PHYSICS_HZ), integration)
    yaw0 = 0.7
    x, y, yaw, v, om = mo.step_base(par, [1.0], [2.0], [yaw0], [0.0], [0.0], 0.5, 0.0, dt=1.0)
    h, a = par.physics_dt, par.max_acceleration
    speeds = np.minimum(a * h * np.arange(1, round(1.0 / h) + 1), 0.5)
    dist = speeds.sum() * h                      # velocity first, then position (semi-implicit)
    assert v[0] == pytest.approx(0.5) and om[0] == 0.0 and yaw[0] == pytest.approx(yaw0)
    assert x[0] == pytest.approx(1.0 + dist * math.cos(yaw0), abs=1e-12)
    assert y[0] == pytest.approx(2.0 + dist * math.sin(yaw0), abs=1e-12)
    assert 0.4 < dist < 0.5                     # slower than an ideal unicycle's 0.5 m
    # from rest, the first physics step is at full torque on both wheels
    _, _, _, v1, _ = mo.step_base(par, *[np.zeros(1)] * 5, 0.5, 0.0, dt=h)
    assert v1[0] == pytest.approx(a * h)


@pytest.mark.parametrize("integration", ["pybullet", "arc"])
def test_pure_turn_ramps_and_stays_on_the_spot(integration):
    par = mo.MotionConfig.from_world_config(WorldConfig(physics_hz=ENV_PHYSICS_HZ), integration)
    omega = -1.2
    x, y, yaw, v, om = mo.step_base(par, [0.0], [0.0], [0.0], [0.0], [0.0], 0.0, omega, dt=0.5)
    h, alpha = par.physics_dt, par.max_yaw_acceleration
    rates = -np.minimum(alpha * h * np.arange(1, round(0.5 / h) + 1), -omega)
    assert om[0] == pytest.approx(omega) and v[0] == pytest.approx(0.0, abs=1e-12)
    # (the centre of mass behind the axle takes a tiny share of the torque while turning)
    assert yaw[0] == pytest.approx(rates.sum() * h, abs=1e-6)
    # on arcs the reference point stays within ~1e-5 m (the centre of mass's pull on v); on
    # PyBullet's chords the centre of mass drifts outwards and the point creeps by ~0.3 mm
    creep = math.hypot(x[0], y[0])
    assert creep < 2e-5 if integration == "arc" else 1e-4 < creep < 1e-3


def test_commands_beyond_the_limits_are_clipped():
    par = _params(physics_hz=ENV_PHYSICS_HZ)
    state = mo.step_base(par, *_zeros(2), [10.0, -10.0], [0.0, 0.0], dt=2.0)
    assert state[3] == pytest.approx([par.max_linear_speed, -par.max_linear_speed])
    state = mo.step_base(par, *_zeros(2), [0.0, 0.0], [10.0, -10.0], dt=2.0)
    assert state[4] == pytest.approx([par.max_yaw_rate, -par.max_yaw_rate])
    v, om = mo.clip_commands(par, [2.0, -0.3], [0.1, -9.0])
    assert v.tolist() == [par.max_linear_speed, -0.3] and om.tolist() == [0.1, -par.max_yaw_rate]


def test_each_physics_step_respects_the_wheel_torque_and_otherwise_reaches_the_target():
    """Per physics step, each wheel's ground impulse is within wheel_force * dt, and a wheel
    below its bound ends at its rim-speed target (the bounded solution is exact)."""
    par = _params(physics_hz=ENV_PHYSICS_HZ)
    rng = np.random.default_rng(3)
    n = 4000
    state = (rng.uniform(-3, 3, n), rng.uniform(-3, 3, n), rng.uniform(-3, 3, n),
             rng.uniform(-1, 1, n), rng.uniform(-1.5, 1.5, n))
    v_cmd, om_cmd = rng.uniform(-1.3, 1.3, n), rng.uniform(-1.8, 1.8, n)
    h, half = par.physics_dt, par.track / 2
    x, y, yaw, v, om = mo.step_base(par, *state, v_cmd, om_cmd, dt=h)
    v0, om0 = state[3], state[4]
    moment = par.base_mass * par.com_offset
    v_free = v0 + moment * om0 ** 2 / par.mass * h          # before the motors act
    om_free = om0 - moment * v0 * om0 / par.yaw_inertia * h
    total = (v - v_free) * par.mass                          # lam_l + lam_r, N s
    diff = (om - om_free) * par.yaw_inertia / half           # lam_r - lam_l
    lam_l, lam_r = (total - diff) / 2, (total + diff) / 2
    bound = par.wheel_force * h
    assert np.all(np.abs(lam_l) <= bound * (1 + 1e-9)) and np.all(np.abs(lam_r) <= bound * (1 + 1e-9))
    vc, oc = mo.clip_commands(par, v_cmd, om_cmd)
    tl, tr = mo.wheel_targets(par, vc, oc)
    ul, ur = mo.wheel_targets(par, v, om)
    for lam, u, target in ((lam_l, ul, tl), (lam_r, ur, tr)):
        free = np.abs(lam) < bound * (1 - 1e-9)
        assert np.allclose(u[free], target[free], atol=1e-9)
        # at the bound it pushes towards the target and has not passed it
        at = ~free
        assert np.all(np.sign(lam[at]) * (target[at] - u[at]) >= -1e-9)
    assert (np.abs(lam_l) >= bound * (1 - 1e-9)).mean() > 0.3      # the bound was exercised


def test_batch_equals_one_robot_at_a_time_and_out_arrays():
    par = _params(physics_hz=ENV_PHYSICS_HZ)
    rng = np.random.default_rng(7)
    n = 50
    state = [rng.uniform(-3, 3, n), rng.uniform(-3, 3, n), rng.uniform(-3, 3, n),
             rng.uniform(-1, 1, n), rng.uniform(-1.5, 1.5, n)]
    v_cmd, om_cmd = rng.uniform(-1.3, 1.3, n), rng.uniform(-1.8, 1.8, n)
    batch = mo.step_base(par, *state, v_cmd, om_cmd)
    for i in range(n):
        one = mo.step_base(par, *[s[i:i + 1] for s in state], v_cmd[i:i + 1], om_cmd[i:i + 1])
        for b, o in zip(batch, one):
            assert b[i] == o[0]
    out = tuple(s.copy() for s in state)                  # in place: out aliases the inputs
    res = mo.step_base(par, *out, v_cmd, om_cmd, out=out)
    assert all(r is o for r, o in zip(res, out))
    for b, o in zip(batch, out):
        np.testing.assert_array_equal(b, o)
    assert np.all((batch[2] > -math.pi) & (batch[2] <= math.pi))
    pan, tilt = rng.uniform(-4, 4, n), rng.uniform(-1, 1, n)
    pr, tr = rng.uniform(-3, 3, n), rng.uniform(-3, 3, n)
    heads = mo.step_head(par, pan, tilt, pr, tr, (-0.5, 0.8))
    for i in range(n):
        one = mo.step_head(par, pan[i:i + 1], tilt[i:i + 1], pr[i:i + 1], tr[i:i + 1], (-0.5, 0.8))
        assert all(h[i] == o[0] for h, o in zip(heads, one))


def test_head_rates_are_clipped_to_the_speed_and_tilt_limits():
    par = _params(physics_hz=ENV_PHYSICS_HZ, max_pan_rate=2.0, max_tilt_rate=1.5)
    lo, hi = -0.5, 0.8
    pan, tilt, pr, tr = mo.step_head(par, [0.0, 1.0, 3.0], [0.0, 0.7, -0.45], [5.0, -0.3, -5.0],
                                     [0.4, 5.0, -5.0], (lo, hi))
    dt = par.control_dt
    assert pr.tolist() == [2.0, -0.3, -2.0]
    assert pan == pytest.approx([2.0 * dt, 1.0 - 0.3 * dt, 3.0 - 2.0 * dt])
    assert tr == pytest.approx([0.4, (hi - 0.7) / dt, (lo + 0.45) / dt])     # stops at the limits
    assert tilt == pytest.approx([0.4 * dt, hi, lo])
    # outside the limits already: never pushed further out, free to come back
    _, tilt, _, tr = mo.step_head(par, [0.0, 0.0], [hi + 0.1, hi + 0.1], [0.0, 0.0], [1.0, -1.0], (lo, hi))
    assert tr.tolist() == [0.0, -1.0] and tilt == pytest.approx([hi + 0.1, hi + 0.1 - dt])
    assert mo.world_pan([3.0], [0.5])[0] == pytest.approx(3.5 - 2 * math.pi)


def test_optical_centre_is_above_the_reference_point():
    c = mo.optical_centre([1.0, -2.0], [0.5, 3.0], 0.4)
    np.testing.assert_array_equal(c, [[1.0, 0.5, 0.4], [-2.0, 3.0, 0.4]])
    out = np.empty((2, 3))
    assert mo.optical_centre([1.0, -2.0], [0.5, 3.0], 0.4, out=out) is out


def test_bad_input_raises_value_errors_naming_the_argument():
    par = _params(physics_hz=ENV_PHYSICS_HZ)
    z = np.zeros(3)
    with pytest.raises(ValueError, match="config"):
        mo.MotionConfig.from_world_config({"physics_hz": 60})
    with pytest.raises(ValueError, match="integration"):
        mo.MotionConfig.from_world_config(WorldConfig(), "euler")
    with pytest.raises(ValueError, match="yaw_inertia"):
        mo.MotionConfig(**{**par.__dict__, "yaw_inertia": -1.0})
    with pytest.raises(ValueError, match="control_dt"):
        mo.MotionConfig(**{**par.__dict__, "control_dt": 0.105})
    with pytest.raises(ValueError, match="omega"):
        mo.step_base(par, z, z, z, z, np.zeros(2), 0.0, 0.0)
    with pytest.raises(ValueError, match="v_cmd"):
        mo.step_base(par, z, z, z, z, z, [0.0, np.nan, 0.0], 0.0)
    with pytest.raises(ValueError, match="^x: expected an array of shape"):
        mo.step_base(par, np.zeros((3, 1)), z, z, z, z, 0.0, 0.0)
    with pytest.raises(ValueError, match="dt"):
        mo.step_base(par, z, z, z, z, z, 0.0, 0.0, dt=0.01)
    with pytest.raises(ValueError, match="dt"):
        mo.step_base(par, z, z, z, z, z, 0.0, 0.0, dt=-0.1)
    with pytest.raises(ValueError, match="out"):
        mo.step_base(par, z, z, z, z, z, 0.0, 0.0, out=(z,) * 4)
    with pytest.raises(ValueError, match="tilt_limits"):
        mo.step_head(par, z, z, 0.0, 0.0, (0.5, -0.5))
    with pytest.raises(ValueError, match="tilt_joint"):
        mo.step_head(par, z, np.zeros(4), 0.0, 0.0, (-0.5, 0.5))
    with pytest.raises(ValueError, match="mount_height"):
        mo.optical_centre(z, z, -0.4)


# ------------------------------------------------------------------------------ PyBullet vs model
def _scenarios():
    # free driving: layouts with box obstacles (occluded_corridor) would end in collisions
    out = [sc for sc in map(fovgym.load_scenario, fovgym.shipped_scenarios()) if not sc.obstacles]
    for seed in (11, 12):
        sc, _ = random_scenario(np.random.default_rng(seed), region_fn=analytic_rna)
        out.append(sc)
    return out


SCENARIOS = _scenarios()


def _drive(sc, cfg: WorldConfig, seed: int, held: bool) -> Drift:
    """World and the model open loop on the same 200 random commands: the largest errors."""
    e = drive(sc, cfg, random_commands(np.random.default_rng(seed), STEPS, held))
    assert e.collision_step is None, f"{sc.name} seed {seed}: the drive hit something at step {e.collision_step}"
    return e


@pytest.mark.parametrize("held", [False, True], ids=["new-command-every-step", "held-commands"])
@pytest.mark.parametrize("sc", SCENARIOS, ids=[f"{i}-{s.name}" for i, s in enumerate(SCENARIOS)])
def test_pybullet_world_stays_on_the_model_for_200_steps(sc, held):
    cfg = WorldConfig(physics_hz=ENV_PHYSICS_HZ)
    for seed in (0, 1):
        e = _drive(sc, cfg, seed, held)
        print(f"{sc.name} seed {seed} held={held}: position {e.position * 100:.2f} cm, yaw {e.yaw:.4f} rad, "
              f"head {e.head:.4f} rad, centre {e.centre * 1000:.2f} mm, unicycle {e.unicycle * 100:.1f} cm")
        assert e.position < MAX_POSITION_ERROR
        assert e.yaw < MAX_YAW_ERROR
        assert e.head < MAX_HEAD_ERROR
        assert e.centre < MAX_CENTRE_ERROR
        # the comparison can tell a model apart: an ideal unicycle is far off on the same drive
        assert e.unicycle > 4 * MAX_POSITION_ERROR


@pytest.mark.parametrize("hz", [ENV_PHYSICS_HZ, 240])
def test_turn_on_the_spot_matches_pybullet_to_the_micrometre(hz):
    """The integration scheme is PyBullet's: the same small creep of the reference point."""
    cfg = WorldConfig(physics_hz=hz)
    with World("paper_sim", cfg) as w:
        w.reset(1.0, 0.0, 0.0, 0.0, 0.0)
        for _ in range(5):
            w.apply(0.0, -1.2)
            w.step()
        s = w.state()
    x, y, yaw, _, om = mo.step_base(mo.MotionConfig.from_world_config(cfg), [1.0], [0.0], [0.0], [0.0], [0.0],
                                    0.0, -1.2, dt=0.5)
    assert math.hypot(s.x - 1.0, s.y) > 5e-5                      # there is a creep to match
    assert math.hypot(s.x - x[0], s.y - y[0]) < 5e-6
    assert s.yaw == pytest.approx(yaw[0], abs=1e-4) and s.omega == pytest.approx(om[0], abs=1e-3)


def test_pybullet_world_stays_on_the_model_at_the_default_physics_rate():
    """WorldConfig's default 240 Hz: the same bounds (the model is closer still)."""
    e = _drive(SCENARIOS[1], WorldConfig(), seed=2, held=False)
    assert e.position < MAX_POSITION_ERROR and e.yaw < MAX_YAW_ERROR
    assert e.head < MAX_HEAD_ERROR and e.centre < MAX_CENTRE_ERROR


def test_the_model_loads_without_pybullet():
    """fovgym.sim.motion (and its parameters from a WorldConfig) must not load PyBullet: a safety
    shield imports it next to the batched env."""
    import subprocess
    import sys
    code = ("import sys, fovgym.sim.motion as mo; from fovgym.sim import WorldConfig; "
            "mo.MotionConfig.from_world_config(WorldConfig()); "
            "print('pybullet' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_predict_one_is_step_base_for_one_robot():
    """The float fast path the PyBullet env's tracker uses per step equals the batched model."""
    from fovgym.sim.motion import predict_one

    params = mo.MotionConfig.from_world_config(WorldConfig(physics_hz=60, control_hz=10))
    rng = np.random.default_rng(0)
    for _ in range(200):
        yaw, v, om, vc, oc = rng.uniform(-3, 3), rng.uniform(-1, 1), rng.uniform(-1.5, 1.5), \
            rng.uniform(-1.3, 1.3), rng.uniform(-2, 2)
        dx, dy, turn = predict_one(params, yaw, v, om, vc, oc)
        x, y, yaw1, _, _ = mo.step_base(params, [0.0], [0.0], [yaw], [v], [om], [vc], [oc])
        assert abs(dx - x[0]) < 1e-12 and abs(dy - y[0]) < 1e-12
        assert abs(math.remainder(yaw + turn - yaw1[0], 2 * math.pi)) < 1e-12


def test_cone_friction_must_be_a_bool():
    with pytest.raises(ValueError, match="cone_friction"):
        WorldConfig(cone_friction=0)
