"""lfdnav: learning-from-demonstration navigation — maps, an A* expert, tree ensembles, the
paper's evaluation protocol and a Gymnasium environment, backed by Rust.

>>> import lfdnav
>>> X, y = lfdnav.demos(lfdnav.validation_maps())
>>> model = lfdnav.RandomForestClassifier(n_estimators=20, random_state=0).fit(X, y)
>>> lfdnav.evaluate(model)["tr"]  # doctest: +SKIP
>>> results, models = lfdnav.reproduce(seed=0, dagger_rounds=0)  # doctest: +SKIP
"""
from ._lfdnav import (
    InvalidDataError,
    InvalidParameterError,
    Map,
    MapFormatError,
    MapSet,
    ModelFormatError,
    NativeModel,
    Navigator,
    OutOfBoundsError,
    __version__,
    astar,
    training_maps,
    validation_maps,
)
from ._api import ACTION_NAMES, FEATURE_NAMES, OUTCOME_NAMES, ExpertPolicy, demos, evaluate, expert_policy, rollouts
from ._families import ENV_IDS, FAMILY_DESCRIPTIONS, NAV_ID, family_maps, family_names, register_envs as _register_envs
from ._minari import random_policy, to_minari
from ._protocols import (
    DaggerResult,
    ReproduceResult,
    SeedsResult,
    SeedsSummary,
    dagger,
    parse_seeds,
    regimes,
    regimes_seeds,
    reproduce,
    reproduce_seeds,
    robustness,
    robustness_seeds,
    summarize,
    unseen,
)
from .estimators import (
    AdaBoostClassifier,
    BaggingClassifier,
    DecisionTreeClassifier,
    GradientBoostingClassifier,
    LoadedModel,
    RandomForestClassifier,
    VotingClassifier,
    XGBoostModel,
    load_model,
)

__all__ = [
    "__version__",
    "ACTION_NAMES",
    "FEATURE_NAMES",
    "AdaBoostClassifier",
    "BaggingClassifier",
    "DaggerResult",
    "DecisionTreeClassifier",
    "ENV_IDS",
    "NAV_ID",
    "FAMILY_DESCRIPTIONS",
    "ExpertPolicy",
    "GradientBoostingClassifier",
    "InvalidDataError",
    "InvalidParameterError",
    "LoadedModel",
    "Map",
    "MapFormatError",
    "MapSet",
    "ModelFormatError",
    "NativeModel",
    "Navigator",
    "NavEnv",
    "OUTCOME_NAMES",
    "OutOfBoundsError",
    "RandomForestClassifier",
    "ReproduceResult",
    "VotingClassifier",
    "XGBoostModel",
    "astar",
    "dagger",
    "demos",
    "evaluate",
    "expert_policy",
    "family_maps",
    "family_names",
    "load_model",
    "parse_seeds",
    "random_policy",
    "regimes",
    "regimes_seeds",
    "reproduce",
    "reproduce_seeds",
    "SeedsResult",
    "summarize",
    "SeedsSummary",
    "rollouts",
    "robustness",
    "robustness_seeds",
    "to_minari",
    "training_maps",
    "unseen",
    "validation_maps",
    "VecNavEnv",
]

# With gymnasium installed, `gymnasium.make("lfdnav/Validation-v0")` etc. work after `import lfdnav`
# (only gymnasium's registry is imported here; the environments load on first make).
_register_envs()


def __getattr__(name: str):
    if name == "NavEnv":  # gymnasium is optional: import it only when asked for
        from .env import NavEnv

        return NavEnv
    if name == "VecNavEnv":
        from .vec_env import VecNavEnv

        return VecNavEnv
    raise AttributeError(f"module 'lfdnav' has no attribute {name!r}")
