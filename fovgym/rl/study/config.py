"""A study's config (``configs/study.yaml``, ``fovgym study --config``): a grid of recipe
variants x training seeds, how each trial's final model is evaluated (the validation set
and the reported sets) and what ``fovgym report`` computes. Every key is checked
(:func:`fovgym.core.schema.read_dataclass`). Reading a study config imports neither Ray nor
PyBullet nor torch.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

from fovgym.core.errors import ConfigError
from fovgym.core.schema import Section, option, plain, read_dataclass
from fovgym.rl.recipe import RecipeConfig, load_recipe, read_config_yaml
from fovgym.rl.seeds import parse_seeds
from fovgym.rl.validation import VALIDATION_LAYOUT, VALIDATION_SEEDS

SOURCE = "study config"
DEFAULT_STUDY = "study"
"""The shipped study ``fovgym study`` uses by default (``configs/study.yaml``, FovNav-v2)."""
VALIDATION = "validation"
"""Name of the validation set (the shipped-seed pick uses it, the report does not)."""
BASELINES = ("rna_planner", "straight")


@dataclass(frozen=True)
class EvalSet:
    """One evaluation set: a scenario (``random``: random layouts), seeds and env overrides.

    Attributes:
        scenario: scenario name or YAML path, or ``random``.
        seeds: episode seeds, e.g. ``10000-10099`` or ``1,2,3``.
        env_config: evaluation env overrides (e.g. ``{layout: {pool_seed: 1}}``).
    """

    scenario: str = option("random", "scenario name, YAML path or 'random'")
    seeds: str = option("10000-10099", "episode seeds, e.g. 10000-10099 or 1,2,3")
    env_config: dict = option(factory=dict, doc="evaluation env overrides")

    def seed_list(self) -> list[int]:
        return parse_seeds(self.seeds)


def _check_seeds(sec: Section, key: str, value: str) -> None:
    try:
        if not parse_seeds(value):
            raise ValueError
    except ValueError:
        raise sec.fail(key, f"expected seeds like 10000-10099 or 1,2,3, got {value!r}") from None


def _read_eval_set(sec: Section, key: str, default: Any) -> EvalSet:
    sub = sec.section(key, {})
    value = read_dataclass(sub, default if isinstance(default, EvalSet) else EvalSet())
    _check_seeds(sub, "seeds", value.seeds)
    return value


def _read_sets(sec: Section, key: str, default: Any) -> dict[str, EvalSet]:
    raw = sec.raw(key, {k: plain(v) for k, v in default.items()})
    if not isinstance(raw, Mapping) or not raw:
        raise sec.fail(key, "expected a non-empty mapping of set names to {scenario, seeds, env_config}")
    inner = Section(raw, sec.source, sec.key_path(key), sec.error)
    out = {}
    for name in raw:
        if name == VALIDATION:
            raise inner.fail(str(name), f"{VALIDATION!r} is the validation set: give it as evaluation.validation")
        out[str(name)] = _read_eval_set(inner, name, None)
    inner.done()
    return out


def _read_variants(sec: Section, key: str, default: Any) -> dict[str, tuple[str, ...]]:
    raw = sec.raw(key, {k: list(v) for k, v in default.items()})
    if not isinstance(raw, Mapping) or not raw:
        raise sec.fail(key, "expected a non-empty mapping of variant names to lists of key.path=value overrides")
    out = {}
    for name, overrides in raw.items():
        path = sec.key_path(f"{key}.{name}")
        if not isinstance(name, str) or not name or any(not (c.isalnum() or c in "-_") for c in name):
            raise sec.error(sec.source, path, "expected a variant name of letters, digits, - and _")
        if overrides is None:
            overrides = []
        if isinstance(overrides, str) or not isinstance(overrides, Sequence) or \
                any(not isinstance(o, str) or "=" not in o for o in overrides):
            raise sec.error(sec.source, path, f"expected a list of key.path=value overrides, got {overrides!r}")
        out[name] = tuple(overrides)
    return out


def _read_strings(sec: Section, key: str, default: Any) -> tuple[str, ...]:
    raw = sec.sequence(key, list(default))
    if any(not isinstance(v, str) for v in raw):
        raise sec.fail(key, f"expected a list of strings, got {raw!r}")
    return tuple(raw)


def _read_pairs(sec: Section, key: str, default: Any) -> tuple[tuple[str, str], ...]:
    raw = sec.sequence(key, [list(p) for p in default])
    for i, pair in enumerate(raw):
        if isinstance(pair, str) or not isinstance(pair, Sequence) or len(pair) != 2 or \
                any(not isinstance(v, str) for v in pair):
            raise sec.error(sec.source, sec.key_path(f"{key}[{i}]"), f"expected [variant, other], got {pair!r}")
    return tuple((str(a), str(b)) for a, b in raw)


def _read_seeds(sec: Section, key: str, default: Any) -> tuple[int, ...]:
    raw = sec.sequence(key, list(default))
    if not raw or any(isinstance(v, bool) or not isinstance(v, int) or v < 0 for v in raw) or \
            len(set(raw)) != len(raw):
        raise sec.fail(key, f"expected a non-empty list of distinct integers >= 0, got {raw!r}")
    return tuple(int(v) for v in raw)


@dataclass(frozen=True)
class StudyEvaluationConfig:
    """How each trial's final model is evaluated.

    Attributes:
        validation: the set the shipped seed is picked on (never reported as a result).
        sets: the reported sets, by name.
        baselines: planners evaluated once per set beside the trials.
    """

    validation: EvalSet = option(EvalSet("random", VALIDATION_SEEDS, {"layout": dict(VALIDATION_LAYOUT)}),
                                 "validation set (shipped-seed pick)", reader=_read_eval_set)
    sets: dict = option(factory=lambda: {"test": EvalSet()}, doc="reported sets by name", reader=_read_sets)
    baselines: tuple[str, ...] = option(BASELINES, "planners evaluated beside the trials", reader=_read_strings)


@dataclass(frozen=True)
class ReportConfig:
    """What ``fovgym report`` computes.

    Attributes:
        comparisons: ``[variant, other]`` pairs: probability that ``variant`` improves on
            ``other``.
        confidence: confidence level of the intervals.
        resamples: bootstrap resamples per interval.
    """

    comparisons: tuple = option((), "[variant, other] pairs for the probability of improvement",
                                reader=_read_pairs)
    confidence: float = option(0.95, "confidence level", lo=0.5, hi=1.0, hi_open=True)
    resamples: int = option(2000, "bootstrap resamples per interval", lo=100)


@dataclass(frozen=True)
class StudyConfig:
    """A study (``configs/study.yaml``).

    Attributes:
        name: study name (default directory ``runs/study/<name>``).
        recipe: base training recipe, a shipped name or a YAML path.
        overrides: ``key.path=value`` overrides applied to every variant (before its own).
        variants: variant name -> its overrides of the recipe.
        seeds: training seeds (each variant is trained once per seed).
        cpus_per_trial: CPUs Ray reserves per trial.
        max_failures: retries of a failed trial.
        max_concurrent: trials at once (0: as many as the CPUs allow).
        evaluation: see :class:`StudyEvaluationConfig`.
        report: see :class:`ReportConfig`.
    """

    name: str = option("study", "study name")
    recipe: str = option("ppo", "base recipe: shipped name or YAML path")
    overrides: tuple[str, ...] = option((), "overrides applied to every variant", reader=_read_strings)
    variants: dict = option(factory=lambda: {"ppo": ()}, doc="variant name -> overrides", reader=_read_variants)
    seeds: tuple[int, ...] = option((0,), "training seeds", reader=_read_seeds)
    cpus_per_trial: float = option(1.0, "CPUs reserved per trial", lo=0.0, lo_open=True)
    max_failures: int = option(2, "retries of a failed trial", lo=0)
    max_concurrent: int = option(0, "trials at once (0: as the CPUs allow)", lo=0)
    evaluation: StudyEvaluationConfig = option(factory=StudyEvaluationConfig, doc="per-trial evaluation")
    report: ReportConfig = option(factory=ReportConfig, doc="fovgym report settings")

    def __post_init__(self) -> None:
        for i, (a, b) in enumerate(self.report.comparisons):
            for name in (a, b):
                if name not in self.variants and name not in self.evaluation.baselines:
                    raise ConfigError(SOURCE, f"report.comparisons[{i}]", f"unknown variant {name!r}; "
                                      f"variants: {', '.join(self.variants)}")

    def to_dict(self) -> dict[str, Any]:
        return plain(self)


def parse_study_config(data: Mapping[str, Any] | None = None, source: str = SOURCE) -> StudyConfig:
    """A :class:`StudyConfig` from a nested dict; an unknown key raises ConfigError naming its path."""
    return read_dataclass(Section({} if data is None else data, source, error=ConfigError), StudyConfig())


def load_study(name_or_path: "str | Path | None" = None, overrides: Sequence[str] = ()) -> StudyConfig:
    """Read a study (shipped name such as ``study`` or a YAML path) with ``key.path=value`` overrides."""
    data, source = read_config_yaml(DEFAULT_STUDY if name_or_path is None else name_or_path, overrides)
    return parse_study_config(data, source=source)


def variant_recipe(study: StudyConfig, variant: str, seed: int | None = None) -> RecipeConfig:
    """The :class:`~fovgym.rl.recipe.RecipeConfig` of ``variant`` (with ``seed`` if given):
    the base recipe, then the study's overrides, then the variant's."""
    extra = [f"name={variant}" if seed is None else f"name={variant}_seed{seed}", "progress_bar=false"]
    if seed is not None:
        extra.append(f"seed={seed}")
    return load_recipe(study.recipe, [*study.overrides, *study.variants[variant], *extra])
