"""The RL verbs: ``fovgym train|eval|pick|ship|dataset|imitate|study|report``.

Each verb is a :class:`fovgym.cli.parsing.Command`: its help, its description, how it adds
its arguments and how it runs parsed arguments. The modules behind a verb are imported when
it runs (recipes and studies bring shapely and scipy, training and evaluation PyBullet,
torch, SB3 and Ray), so ``fovgym --help`` starts fast and ``fovgym report`` loads neither
PyBullet nor torch nor Ray.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fovgym.cli.parsing import Command, command_line, parse_env_config
from fovgym.core.errors import ConfigError
from fovgym.envs import DEFAULT_ENV_ID
from fovgym.rl.policy import SHIPPED
from fovgym.rl.runs import CONFIG_FILE
from fovgym.rl.seeds import parse_seeds
from fovgym.rl.summary import markdown_table
from fovgym.rl.validation import QUALITY_EPISODES, VALIDATION_SEEDS


# ---------------------------------------------------------------------------- train
def add_train_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", default="ppo",
                        help="training recipe: a shipped name (configs/<name>.yaml) or a YAML path")
    parser.add_argument("--run-dir", default=None, help="run directory (default runs/ppo/<name>)")
    parser.add_argument("--resume", metavar="RUN_DIR", default=None,
                        help="continue the run in RUN_DIR from its last complete checkpoint")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override a config key, e.g. env.config.observation.rna=none (repeatable)")
    parser.add_argument("--steps", type=int, default=None, help="override total_timesteps (env steps)")
    parser.add_argument("--seed", type=int, default=None, help="override seed")
    parser.add_argument("--n-envs", type=int, default=None, help="override n_envs")
    parser.add_argument("--no-progress", action="store_true",
                        help="no progress bars (the layout pool's and SB3's); FOVGYM_PROGRESS=0 also silences "
                             "the pool's")
    parser.add_argument("--engine", choices=("sb3", "rllib"), default=None,
                        help="training library (default: the recipe's engine, sb3); rllib needs the [ray] extra")
    parser.add_argument("--address", default=None,
                        help="engine rllib: Ray cluster address (HEAD:6379 or auto; default a local Ray instance)")
    parser.add_argument("--eval-episodes", type=_episodes, default=QUALITY_EPISODES, metavar="N",
                        help="validation episodes of the quality check that ends a run (success and steps in view "
                             "of the final model; in the batched env, in PyBullet for image and RLlib runs)")
    parser.add_argument("--no-eval", action="store_true", help="no quality check (the same as --eval-episodes 0)")


def recipe_list() -> str:
    """The epilog of ``fovgym train --help``: the shipped recipes and their env ids."""
    from fovgym.rl.recipe import DEFAULT_RECIPE, shipped_recipes

    recipes = shipped_recipes()
    width = max(map(len, recipes))
    lines = [f"  {name:<{width}}  {env_id}{'  (the default)' if name == DEFAULT_RECIPE else ''}"
             for name, env_id in recipes.items()]
    return "shipped recipes (--config NAME) and the env each trains on:\n" + "\n".join(lines)


def _episodes(text: str) -> int:
    """``--eval-episodes``: an integer >= 0."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}")
    return value


def run_train(args: argparse.Namespace, prog: str = "fovgym"):
    """Train as the command line says (``--resume`` reads the run's own config.yaml)."""
    from fovgym.rl.recipe import EngineKind, load_recipe  # shapely, scipy (the shield's geometry)

    overrides = list(args.overrides)
    for key, value in (("total_timesteps", args.steps), ("seed", args.seed), ("n_envs", args.n_envs)):
        if value is not None:
            overrides.append(f"{key}={value}")
    if args.no_progress:
        overrides.append("progress_bar=false")
    if getattr(args, "engine", None) is not None:
        overrides.append(f"engine={args.engine}")
    command = command_line(prog)
    if args.resume is not None:
        run_dir = Path(args.resume)
        if not (run_dir / CONFIG_FILE).is_file():
            raise FileNotFoundError(f"--resume {run_dir}: no {CONFIG_FILE} (is it a training run directory?)")
        cfg, run_dir, resume = load_recipe(run_dir / CONFIG_FILE, overrides), run_dir, True
    else:
        cfg, run_dir, resume = load_recipe(args.config, overrides), args.run_dir, False
    quality_episodes = 0 if getattr(args, "no_eval", False) else getattr(args, "eval_episodes", QUALITY_EPISODES)
    if cfg.engine is EngineKind.RLLIB:
        from fovgym.rl.rllib.trainer import train_rllib
        result = train_rllib(cfg, run_dir, resume=resume, command=command, address=getattr(args, "address", None),
                             quality_episodes=quality_episodes)
    else:
        from fovgym.rl.train import train  # SB3 and torch
        result = train(cfg, run_dir, resume=resume, command=command, quality_episodes=quality_episodes)
    print(f"{result.run_dir}: {result.num_timesteps} steps ({result.steps_this_run} in this run, "
          f"{result.wall_time_s:.1f} s, {result.steps_per_s:.0f} steps/s)"
          + (f", resumed from {result.resumed_from}" if result.resumed_from is not None else ""))
    print(_quality_line(result.quality, quality_episodes == 0, result.run_dir))
    return result


def _quality_line(quality: dict | None, skipped: bool, run_dir: Path) -> str:
    """The run's last line: its quality on a few validation episodes, or how to measure it."""
    if quality:
        return (f"quality: {quality['success_rate']:.0%} success, {quality['in_view_fraction']:.1%} of steps with "
                f"every point in view on {quality['episodes']} validation episodes (seeds {quality['seeds']}, "
                f"{quality['env']} env); fovgym eval {run_dir} --scenario random measures it in PyBullet")
    why = ("skipped (--no-eval or --eval-episodes 0)" if skipped
           else "not run (a fixed scenario: its validation is the scenario itself)")
    return f"quality check {why}: fovgym eval {run_dir} measures the run"


# ---------------------------------------------------------------------------- eval
def add_eval_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("policies", nargs="*", default=None, metavar="POLICY",
                        help="policy specs (see below), each optionally LABEL=SPEC (default: rna_planner, straight "
                             "and the shipped policies)")
    parser.add_argument("--scenario", action="append", default=None,
                        help="scenario name, YAML path or 'random' (repeatable; default paper_sim)")
    parser.add_argument("--seeds", default="10000-10019",
                        help="episode seeds, e.g. 0-9 or 1,2,3 (10000-10099: the held-out evaluation seeds)")
    parser.add_argument("--env", default=DEFAULT_ENV_ID, help="env id")
    parser.add_argument("--env-config", default=None, help="env config overrides as YAML/JSON text")
    parser.add_argument("--safety-margin", type=float, default=None,
                        help="RNA planner safety margin, m (default: the planner's)")
    parser.add_argument("--out", default="runs/eval", help="output folder")
    parser.add_argument("--no-figures", action="store_true", help="skip the figures")
    parser.add_argument("--gif", action="store_true",
                        help="also write camera_<scenario>_<policy>.gif (camera view and map, first seed)")
    parser.add_argument("--visibility", choices=("env", "detector"), default="env",
                        help="what counts as in view: the env's model (default) or 'detector', a marker OpenCV "
                             "decodes in the camera image (v2 ids; needs the [vision] extra)")


def run_eval(args: argparse.Namespace, prog: str = "fovgym"):
    import gymnasium

    from fovgym.rl.evaluate import evaluate  # PyBullet and the planners
    from fovgym.rl.policy_specs import default_policies

    try:
        gymnasium.spec(args.env)
    except gymnasium.error.Error as exc:
        raise ConfigError("--env", args.env, str(exc)) from None
    planner_kwargs = {} if args.safety_margin is None else {"safety_margin": args.safety_margin}
    result = evaluate(args.policies or default_policies(args.env), scenarios=args.scenario or ["paper_sim"],
                      seeds=parse_seeds(args.seeds), out=args.out, env_id=args.env,
                      env_config=parse_env_config(args.env_config), planner_kwargs=planner_kwargs,
                      figures=not args.no_figures, gif=args.gif, visibility=args.visibility)
    print(markdown_table(result.rows), end="")
    print(f"wrote {', '.join(str(p) for p in result.outputs.values())} ({result.wall_time_s:.1f} s)")
    return result


# ---------------------------------------------------------------------------- pick, ship
def add_pick_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run_dir", type=Path, help="training run directory (holds config.yaml, checkpoints/)")
    parser.add_argument("--seeds", default=VALIDATION_SEEDS, help="validation seeds")
    parser.add_argument("--env-config", default=None, help="evaluation env overrides as YAML/JSON text")


def run_pick(args: argparse.Namespace, prog: str = "fovgym"):
    from fovgym.rl.pick import pick  # PyBullet and the planners

    chosen = pick(args.run_dir, parse_seeds(args.seeds), parse_env_config(args.env_config))
    print(markdown_table(chosen["rows"]), end="")
    n = chosen["num_timesteps"]
    print(f"pick: step {n} -> fovgym ship {args.run_dir} --name NAME --which step:{n}")
    return chosen


def add_ship_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run_dir", type=Path, help="training run directory to take the model from (see --which)")
    parser.add_argument("--name", required=True, help="policy name (file stem in fovgym/policies/)")
    parser.add_argument("--which", default="best", help="the run's model: final, best, latest or step:N")
    parser.add_argument("--out", type=Path, default=SHIPPED, help="folder (default: the package's policies/)")
    parser.add_argument("--notes", default="", help="free text stored with the policy")
    parser.add_argument("--display-name", default=None,
                        help="how tables and figures name the policy, e.g. 'PPO, RNA channel' (default: NAME)")


def run_ship(args: argparse.Namespace, prog: str = "fovgym"):
    from fovgym.rl.ship import ship  # SB3 and torch

    info = ship(args.run_dir, args.name, args.which, args.out, args.notes, args.display_name)
    print(f"shipped {args.out / args.name}.zip ({info['trained']['num_timesteps']} steps, {args.which})")
    return info


# ---------------------------------------------------------------------------- dataset
def add_dataset_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", default="ppo",
                        help="training recipe whose env the episodes run in (a shipped name or a YAML path)")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override a recipe key, e.g. env.config.layout.pool_size=64 (repeatable)")
    parser.add_argument("--policy", default="rna_planner",
                        help="the policy whose episodes are stored: a policy spec of fovgym eval (default rna_planner)")
    parser.add_argument("--seeds", default="0-199", help="episode seeds, training seeds only (default 0-199)")
    parser.add_argument("--id", dest="dataset_id", default=None,
                        help="Minari dataset id (default fovgym/<recipe name>-<policy>-v0)")
    parser.add_argument("--out", default=None,
                        help="Minari's datasets folder (default $MINARI_DATASETS_PATH or ~/.minari/datasets)")
    parser.add_argument("--no-progress", action="store_true", help="no progress line")


def run_dataset(args: argparse.Namespace, prog: str = "fovgym"):
    from fovgym.rl.dataset import write_dataset  # Minari, PyBullet, the planners
    from fovgym.rl.recipe import load_recipe

    cfg = load_recipe(args.config, list(args.overrides))
    result = write_dataset(cfg, parse_seeds(args.seeds), policy=args.policy, dataset_id=args.dataset_id,
                           out=args.out, progress=not args.no_progress)
    print(f"wrote {result.path}: {result.episodes} episodes, {result.steps} steps, {result.successes} successes "
          f"({result.wall_time_s:.1f} s); read it with minari.load_dataset({result.dataset_id!r})")
    return result


def add_imitate_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("dataset", help="Minari dataset id (written by fovgym dataset)")
    parser.add_argument("--datasets", default=None,
                        help="Minari's datasets folder (default $MINARI_DATASETS_PATH or ~/.minari/datasets)")
    parser.add_argument("--config", default="ppo",
                        help="training recipe of the learner: its env, observation and network (default ppo)")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override a recipe key (repeatable)")
    parser.add_argument("--run-dir", default=None, help="run directory (default runs/ppo/bc_<recipe name>)")
    parser.add_argument("--seed", type=int, default=None, help="override the recipe's seed")
    parser.add_argument("--epochs", type=_positive, default=30, help="passes over the data per fit (default 30)")
    parser.add_argument("--dagger", type=_episodes, default=0, metavar="ROUNDS",
                        help="DAgger rounds after behaviour cloning (default 0: behaviour cloning only)")
    parser.add_argument("--dagger-episodes", type=_positive, default=20,
                        help="learner episodes per DAgger round (default 20; training seeds 5000 on)")
    parser.add_argument("--eval-episodes", type=_episodes, default=QUALITY_EPISODES, metavar="N",
                        help="validation episodes of the quality check that ends the run (default: %(default)s)")
    parser.add_argument("--no-progress", action="store_true", help="no progress lines")


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}")
    return value


def run_imitate(args: argparse.Namespace, prog: str = "fovgym"):
    from fovgym.rl.imitation import ImitationConfig, imitate  # SB3, torch, Minari
    from fovgym.rl.recipe import load_recipe

    overrides = list(args.overrides) + ([f"seed={args.seed}"] if args.seed is not None else [])
    cfg = load_recipe(args.config, overrides)
    settings = ImitationConfig(epochs=args.epochs, dagger_iterations=args.dagger, dagger_episodes=args.dagger_episodes)
    result = imitate(cfg, args.dataset, datasets=args.datasets, run_dir=args.run_dir, settings=settings,
                     command=command_line(prog), quality_episodes=args.eval_episodes,
                     show_progress=not args.no_progress)
    print(f"{result.run_dir}: trained on {result.num_timesteps} expert-labelled steps ({result.wall_time_s:.1f} s, "
          f"{len(result.iterations)} fit(s))")
    print(_quality_line(result.quality, args.eval_episodes == 0, result.run_dir))
    return result


# ---------------------------------------------------------------------------- study, report
def add_study_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", default="study",
                        help="study config: a shipped name (configs/<name>.yaml) or a YAML path")
    parser.add_argument("--study-dir", default=None, help="study directory (default runs/study/<name>)")
    parser.add_argument("--resume", metavar="STUDY_DIR", default=None,
                        help="restore the study in STUDY_DIR after a stop (finished trials are not rerun)")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override a study key, e.g. seeds=[0,1] (repeatable)")
    parser.add_argument("--address", default=None,
                        help="Ray cluster address (HEAD:6379 or auto; default: a local Ray instance)")
    parser.add_argument("--num-cpus", type=int, default=None, help="CPUs of the local Ray instance (default all)")
    parser.add_argument("--verbose", type=int, default=1, help="Ray Tune verbosity 0-3")


def run_study_command(args: argparse.Namespace, prog: str = "fovgym"):
    from fovgym.rl.study.config import load_study  # shapely, scipy
    from fovgym.rl.study.report import make_report
    from fovgym.rl.study.results import read_study_dir
    from fovgym.rl.study.runner import run_study  # Ray, SB3, PyBullet

    if args.resume is not None:
        study = read_study_dir(args.resume)
        if args.overrides:
            raise ConfigError("--set", "", "a resumed study keeps its own study.yaml; --set applies to new studies")
        result = run_study(study, args.resume, resume=True, address=args.address, num_cpus=args.num_cpus,
                           verbose=args.verbose)
    else:
        result = run_study(load_study(args.config, args.overrides), args.study_dir, address=args.address,
                           num_cpus=args.num_cpus, verbose=args.verbose)
    status = result.status
    print(f"{result.study_dir}: {status['finished']}/{status['total']} trials finished "
          f"({result.wall_time_s:.1f} s, Ray start {result.ray_init_s:.1f} s)")
    for error in result.errors:
        print(f"trial error: {error}", file=sys.stderr)
    report = make_report(result.study_dir)
    print(f"wrote {', '.join(str(p) for p in report.outputs.values())}")
    return result


def add_report_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("study_dir", type=Path, help="study directory (holds study.yaml, trials/)")
    parser.add_argument("--no-figures", action="store_true", help="skip the performance-profile figure")
    parser.add_argument("--no-figure", dest="no_figures", action="store_true", help=argparse.SUPPRESS)


def run_report(args: argparse.Namespace, prog: str = "fovgym"):
    from fovgym.rl.study.report import make_report  # scipy; matplotlib for the figure

    report = make_report(args.study_dir, figure=not args.no_figures)
    print(report.markdown, end="")
    print(f"wrote {', '.join(str(p) for p in report.outputs.values())}")
    return report


POLICY_SPECS = """policy specs:
  rna_planner        plans around the RNA (fovgym.planners.RNAPlanner)
  straight           turns to the goal and drives straight
  shipped[:NAME]     a policy in fovgym/policies/ (no NAME: the first by name)
  RUN_DIR, FILE.zip  a PPO run (its final model) or a model file; an RLlib run
  shielded:SPEC      SPEC with the RNA shield (fovgym.shield) between it and
                     the env
  LABEL=SPEC         SPEC, named LABEL in the tables and figures

example:
  fovgym eval rna_planner straight shipped:ppo_random \\
      shielded:shipped:ppo_random --seeds 10000-10019"""

COMMANDS: dict[str, Command] = {
    "train": Command("train PPO on a recipe (default: the shipped configs/ppo.yaml)", add_train_arguments, run_train,
                     "Train PPO (SB3, or RLlib with --engine rllib) on a training recipe. The run directory gets "
                     "config.yaml, checkpoints, the final model and summary.json; a stopped run continues with "
                     "--resume RUN_DIR.", epilog_factory=recipe_list),
    "eval": Command("evaluate policies and planners on the same seeds", add_eval_arguments, run_eval,
                    "Run each policy for one episode per scenario and seed, print the summary table and write "
                    "summary.csv, summary.json, summary.md and the figures into --out.", POLICY_SPECS),
    "pick": Command("pick a run's checkpoint on validation seeds", add_pick_arguments, run_pick,
                    "Evaluate every complete checkpoint of a training run on the validation seeds and name the "
                    "one to ship (the outputs go to RUN_DIR/pick/)."),
    "ship": Command("copy a trained policy into fovgym/policies/", add_ship_arguments, run_ship,
                    "Copy a training run's model, normalisation statistics and env settings into "
                    "fovgym/policies/ (or --out) as NAME.zip, NAME.vecnormalize.pkl and NAME.yaml."),
    "dataset": Command("write a policy's episodes as a Minari dataset (needs the [minari] extra)",
                       add_dataset_arguments, run_dataset,
                       "Run a policy (the RNA planner by default) for one episode per seed in a training recipe's "
                       "PyBullet env and write the episodes as a Minari dataset: observations, actions, rewards, "
                       "terminations, truncations and infos (the cost among them)."),
    "imitate": Command("behaviour cloning (and DAgger) of the RNA planner from a Minari dataset",
                       add_imitate_arguments, run_imitate,
                       "Fit the recipe's policy network to the actions of a Minari dataset (fovgym dataset), "
                       "optionally followed by DAgger rounds in which the RNA planner labels the states the "
                       "learner visits. The run directory is a training run's: fovgym eval, pick and ship take it."),
    "study": Command("variants x training seeds as Ray Tune trials (needs the [ray] extra)",
                     add_study_arguments, run_study_command,
                     "Train every variant of a study config for each of its seeds as Ray Tune trials, evaluate "
                     "their final models on the study's sets and write the report (needs the [ray] extra)."),
    "report": Command("interval estimates and performance profiles of a study", add_report_arguments, run_report,
                      "Mean and IQM with bootstrap confidence intervals over a study's finished runs, the "
                      "probability of improvement of each named pair and the performance profiles: "
                      "report.md, report.json and profile.png in STUDY_DIR/report/."),
}
