"""Minari datasets from Rust rollouts (``pip install 'lfdnav[minari]'``).

:func:`to_minari` drives the episodes with :func:`lfdnav.rollouts` (in Rust; a Python policy in
lock-step, one call per step) and writes them with Minari's own
``minari.create_dataset_from_buffers``. Minari, Gymnasium and h5py are imported only when it is
called.
"""
from __future__ import annotations

import contextlib
import gc
import os
import shutil
import tempfile
from typing import Any, Dict, List, Optional

import numpy as np

from . import _lfdnav
from ._api import _ENV_DEFAULTS, ACTION_NAMES, OUTCOME_NAMES, _native_of, rollouts
from ._families import ENV_IDS, check_family, family_maps

#: The default author recorded in a dataset (the workspace's ``authors``).
DEFAULT_AUTHOR = "lfdnav developers"

#: The keys of each episode's ``infos`` (one entry per observation).
INFO_KEYS = ("expert_action", "executed_action", "pose", "outcome")



def _import_minari(data_format: str):
    """Minari and its storage backend for ``data_format``, or an ``ImportError`` saying what to install."""
    try:
        import minari
        from minari.dataset._storages import get_minari_storage, get_storage_keys
    except ImportError as e:
        raise ImportError(f"lfdnav.to_minari needs Minari: pip install 'lfdnav[minari]' ({e})") from e
    if data_format not in get_storage_keys():
        raise ValueError(f"data_format must be one of {', '.join(get_storage_keys())}, not {data_format!r}")
    try:
        get_minari_storage(data_format)
    except ImportError as e:
        raise ImportError(f"Minari's {data_format!r} storage is not installed: pip install 'lfdnav[minari]' "
                          f"({e})") from e
    return minari


def random_policy(seed: int = 0):
    """A seeded batch policy of uniformly random actions, ``policy(X) -> int64 (n,)``: what
    :func:`to_minari` drives in lock-step for ``ref_min_score`` (its actions depend on ``seed``
    and on the sequence of batch sizes, so the same rollouts call gives the same episodes)."""
    rng = np.random.default_rng(seed)
    return lambda X: rng.integers(0, len(ACTION_NAMES), size=len(X), dtype=np.int64)


def _policy(policy: Any, seed: int, env: Any):
    """``(driver, name)``: what :func:`lfdnav.rollouts` takes for ``policy``, after checking that a
    model's features and sonar range are the environment's."""
    if isinstance(policy, str):
        if policy == "expert":
            return "expert", "expert (A* on the true map)"
        if policy == "random":
            return random_policy(seed), f"random (uniform actions, numpy default_rng({seed}))"
        if policy == "replan":
            return "replan", "replan (A* replanning on the map the sonars have shown, unknown cells free)"
        if policy == "bug2":
            return "bug2", "bug2 (Bug2 on the sonars)"
        raise ValueError(f"policy must be 'expert', 'replan', 'bug2', 'random', an lfdnav model or a predict "
                         f"callable, not {policy!r}")
    native, _ = _native_of(policy)
    n = env.observation_space.shape[0]
    if native is not None:
        if native.n_features != n:
            raise ValueError(f"policy takes {native.n_features} features but the environment's features="
                             f"{env.features!r} has {n} ({', '.join(env.feature_names)})")
        if native.sonar_range is not None and float(native.sonar_range) != float(env.sonar_range):
            raise ValueError(f"policy was trained with sonar_range={native.sonar_range:g}, the environment has "
                             f"sonar_range={env.sonar_range:g}")
        return policy, f"model {type(policy).__name__} ({native.kind})"
    n_in = getattr(policy, "n_features_in_", None)
    if n_in is not None and int(n_in) != n:
        raise ValueError(f"policy takes {int(n_in)} features but the environment's features={env.features!r} "
                         f"has {n} ({', '.join(env.feature_names)})")
    if not (callable(getattr(policy, "predict", None)) or callable(policy)):
        raise TypeError(f"policy must be 'expert', 'random', an lfdnav model or have predict(X); "
                        f"got {type(policy).__name__}")
    return policy, f"Python policy {type(policy).__name__}"


def _mean_return(trajs: List[Dict[str, Any]]) -> float:
    return float(np.mean([float(np.sum(t["rews"])) for t in trajs]))


def _buffer(EpisodeBuffer: Any, k: int, t: Dict[str, Any], episode_seed: int, route: int, codes: Dict[str, int]):
    """The Minari ``EpisodeBuffer`` of rollout ``t``, the dataset's episode ``k``, which drove
    ``route`` with noise and slip seeded ``episode_seed`` (recorded as the buffer's ``seed`` and
    ``options={"route": route}``: what ``NavEnv.reset`` takes to replay it)."""
    T = len(t["acts"])
    terminations = np.zeros(T, dtype=bool)
    truncations = np.zeros(T, dtype=bool)
    if T:
        terminations[-1] = bool(t["terminal"])
        truncations[-1] = not bool(t["terminal"])
    expert = np.full(T + 1, -1, dtype=np.int64)
    expert[:T] = t["expert_acts"]
    executed = np.full(T + 1, -1, dtype=np.int64)
    executed[1:] = t["executed_acts"]
    outcome = np.full(T + 1, -1, dtype=np.int64)
    outcome[-1] = codes[t["outcome"]]
    infos = {"expert_action": expert, "executed_action": executed,
             "pose": np.asarray(t["poses"], dtype=np.int64), "outcome": outcome}
    return EpisodeBuffer(id=k, seed=int(episode_seed), options={"route": int(route)}, observations=t["obs"],
                         actions=np.asarray(t["acts"], dtype=np.int64),
                         rewards=np.asarray(t["rews"], dtype=np.float64), terminations=terminations,
                         truncations=truncations, infos=infos)


def _round_policy(policy: Any, driver: Any, seed: int, r: int):
    """The driver of round ``r``: ``random_policy(seed + r)`` for ``"random"``, else ``driver``."""
    return random_policy(seed + r) if isinstance(policy, str) and policy == "random" else driver


class _Rounds:
    """The episodes of :func:`to_minari` as Minari buffers, one :func:`lfdnav.rollouts` call per
    round of routes; the next round runs in a worker thread (in Rust, without the interpreter, for
    the expert and lfdnav models) while Minari writes the current one. The first round is run
    at construction, so a policy that fails does so before anything is written."""

    def __init__(self, policy: Any, driver: Any, mapset: Any, episodes: int, seed: int, run: Dict[str, Any]):
        from concurrent.futures import ThreadPoolExecutor

        self.policy, self.driver, self.mapset, self.seed, self.run = policy, driver, mapset, seed, run
        self.routes = mapset.routes
        self.n_rounds = -(-episodes // len(self.routes))
        self.last = episodes - (self.n_rounds - 1) * len(self.routes)
        self._pool = ThreadPoolExecutor(1)
        self._pending = [self._pool.submit(self._round, r) for r in range(min(2, self.n_rounds))]
        self.first = self._pending[0].result()

    def _round(self, r: int) -> List[Dict[str, Any]]:
        ms = self.mapset
        if r == self.n_rounds - 1 and self.last < len(self.routes):
            ms = ms.with_route_list(self.routes[:self.last])
        return rollouts(_round_policy(self.policy, self.driver, self.seed, r), ms, seed=self.seed + r, **self.run)

    def __iter__(self):
        from minari.data_collector import EpisodeBuffer

        codes = {name: i for i, name in enumerate(OUTCOME_NAMES)}
        k = 0
        try:
            for r in range(self.n_rounds):
                trajs = self._pending.pop(0).result()
                if r + 2 < self.n_rounds:
                    self._pending.append(self._pool.submit(self._round, r + 2))
                for i, t in enumerate(trajs):
                    yield _buffer(EpisodeBuffer, k, t, _lfdnav.derive_seed(self.seed + r, i), i, codes)
                    k += 1
        finally:
            self.close()

    def close(self) -> None:
        for f in self._pending:
            f.cancel()
        self._pool.shutdown(wait=True)


@contextlib.contextmanager
def _datasets_path(path: str):
    """``MINARI_DATASETS_PATH`` set to ``path`` for the duration (Minari reads it on each call)."""
    old = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = path
    try:
        yield
    finally:
        if old is None:
            del os.environ["MINARI_DATASETS_PATH"]
        else:
            os.environ["MINARI_DATASETS_PATH"] = old


def to_minari(dataset_id: str, policy: Any = "expert", maps: str = "validation", *,
              episodes: Optional[int] = None, seed: int = 0, overwrite: bool = False,
              max_steps: Optional[int] = _ENV_DEFAULTS["max_steps"],
              sonar_range: Optional[float] = _ENV_DEFAULTS["sonar_range"],
              sonar_sigma: float = _ENV_DEFAULTS["sonar_sigma"], slip: float = _ENV_DEFAULTS["slip"],
              features: Optional[str] = None, detect_loops: bool = _ENV_DEFAULTS["detect_loops"],
              sonar_noise: str = _ENV_DEFAULTS["sonar_noise"],
              author: Optional[str] = DEFAULT_AUTHOR, author_email: Optional[str] = None,
              code_permalink: Optional[str] = None, description: Optional[str] = None,
              algorithm_name: Optional[str] = None, data_format: str = "hdf5"):
    """Writes the episodes of ``policy`` on the map family ``maps`` as the Minari dataset
    ``dataset_id`` (in Minari's datasets folder: ``$MINARI_DATASETS_PATH``, else
    ``~/.minari/datasets``) and returns it as a ``minari.MinariDataset``.

    * ``dataset_id``: Minari's ``(namespace/)name-v(version)``, e.g. ``"lfdnav/validation/expert-v0"``.
      An existing dataset is replaced only with ``overwrite=True``.
    * ``policy``: ``"expert"`` (the A* expert), ``"replan"`` (A* replanning on the map the sonars
      have shown) or ``"bug2"``, ``"random"`` (uniform random actions seeded ``seed``), an lfdnav
      model (run in Rust; its feature count and recorded sonar range must be the environment's),
      or any batch ``predict(X)`` / callable (driven in lock-step).
    * ``maps``: a family name of :data:`lfdnav.ENV_IDS` (``"validation"``, ``"train"``, ``"rooms"``,
      ``"maze"``, ``"narrow"``, ``"movingai"``, ``"paper53"`` ... ``"paper424"``) or its id
      (``"lfdnav/Validation-v0"``, ...). The dataset's environment and ``eval_env`` are that id
      made with the settings given here (``max_steps``, ``sonar_range``, ``sonar_sigma``,
      ``slip``, ``features``, ``detect_loops``, ``sonar_noise``, as for :class:`lfdnav.NavEnv`; only those
      differing from the defaults enter the spec's kwargs), so
      ``dataset.recover_environment()`` is ``gymnasium.make(id, **kwargs)``. ``features=None`` (the
      default) is the feature set an lfdnav model's file records, else ``"paper"``.
    * ``episodes``: how many (default: one per route). They come in rounds over the family's
      ``R`` routes: round ``r`` (episodes ``r·R`` to ``r·R + R − 1``) is
      ``lfdnav.rollouts(policy, gymnasium.make(id, **kwargs), seed=seed + r)`` — route ``i``
      with sonar noise and slip seeded ``lfdnav._lfdnav.derive_seed(seed + r, i)`` —, and a last,
      partial round of ``m`` episodes is that call on the first ``m`` routes. ``"random"`` uses
      ``random_policy(seed + r)`` in round ``r``; another Python policy is one object across
      rounds. Each episode records its noise seed and ``options={"route": i}``
      (``dataset.storage.get_episode_metadata``): ``env.reset(seed=..., options=...)`` and its
      actions replay it. Without noise and slip a deterministic policy repeats its episodes in
      every round.

    Each episode holds ``observations`` ``(T + 1, n_features)`` float32 (columns
    ``metadata["feature_names"]``), ``actions`` ``(T,)``, ``rewards``, ``terminations`` (goal or
    collision), ``truncations`` (step limit or loop) and ``infos`` with one entry per observation:
    ``expert_action`` (−1 at the last observation), ``executed_action`` (−1 at the first),
    ``pose`` ``(x, y, heading)`` and ``outcome`` (−1, then the index into
    :data:`lfdnav.OUTCOME_NAMES` at the last observation).

    Reference scores, over one episode per route with ``seed``, on the same environment:
    ``ref_max_score`` the expert's mean return, ``ref_min_score`` that of :func:`random_policy`
    ``(seed)``. ``author``, ``author_email``, ``code_permalink``, ``description`` (default: the
    observation layout, the policy, the settings and the lfdnav version) and ``algorithm_name``
    (default: the policy) go into Minari's metadata when given (none of them is invented: a
    ``code_permalink`` is recorded only when passed), with ``lfdnav_version``, ``feature_names``,
    ``action_names``, ``outcome_names``, ``family``, ``policy`` and ``seed``.

    Nothing is written until every check has passed and every episode has run, and the dataset is
    built in a hidden temporary folder inside the datasets folder, then renamed into place: a
    failure leaves nothing behind. Errors: ``ImportError`` without Minari (or its storage),
    ``ValueError`` for an existing id without ``overwrite=True``, a malformed id, an unknown family
    or policy, a model whose features or sonar range differ from the environment's, or fewer
    than 1 episode; ``TypeError`` for arguments of the wrong type.
    """
    minari = _import_minari(data_format)
    import gymnasium as gym
    from minari.dataset.minari_dataset import parse_dataset_id
    from minari.namespace import create_namespace, list_local_namespaces
    from minari.storage.datasets_root_dir import get_dataset_path

    if not isinstance(dataset_id, str):
        raise TypeError(f"dataset_id must be a string, not {type(dataset_id).__name__}")
    try:
        namespace, _, _ = parse_dataset_id(dataset_id)
    except ValueError as e:
        raise ValueError(f"dataset_id {dataset_id!r} is not a Minari id ((namespace/)name-v(version)): {e}") from None
    family = check_family(maps, "maps")
    if episodes is not None and (isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer))):
        raise TypeError(f"episodes must be an integer or None, not {episodes!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise TypeError(f"seed must be a non-negative integer, not {seed!r}")
    seed = int(seed)
    target = get_dataset_path(dataset_id)
    if target.exists() and not overwrite:
        raise ValueError(f"dataset_id {dataset_id!r} already exists at {target}; pass overwrite=True to replace it")

    if features is None:
        native, _ = _native_of(policy) if not isinstance(policy, str) else (None, None)
        features = getattr(native, "features", None) or _ENV_DEFAULTS["features"]
    settings = {"max_steps": max_steps, "sonar_range": sonar_range, "sonar_sigma": sonar_sigma, "slip": slip,
                "features": features, "detect_loops": detect_loops, "sonar_noise": sonar_noise}
    env_kwargs = {k: v for k, v in settings.items() if v != _ENV_DEFAULTS[k]}
    env_id = ENV_IDS[family]
    env = gym.make(env_id, **env_kwargs)  # checks the settings
    nav = env.unwrapped
    mapset = family_maps(family)
    n_routes = len(mapset.routes)
    n = n_routes if episodes is None else int(episodes)
    if n < 1:
        raise ValueError(f"episodes must be at least 1, not {n}")
    driver, policy_name = _policy(policy, seed, nav)

    run = {"max_steps": nav.max_steps, "sonar_range": nav.sonar_range, "sonar_sigma": nav.sonar_sigma,
           "slip": nav.slip, "features": nav.features, "detect_loops": nav.detect_loops,
           "sonar_noise": nav.sonar_noise}
    rounds = _Rounds(policy, driver, mapset, n, seed, run)
    try:
        if isinstance(policy, str) and policy == "expert" and n >= n_routes:
            expert_score = _mean_return(rounds.first)
        else:
            expert_score = _mean_return(rollouts("expert", mapset, seed=seed, **run))
        random_score = _mean_return(rollouts(random_policy(seed), mapset, seed=seed, **run))
    except BaseException:
        rounds.close()
        raise

    names = list(nav.feature_names)
    if description is None:
        setting_text = ", ".join(f"{k}={v!r}" for k, v in env_kwargs.items()) or "defaults"
        description = (
            f"lfdnav {_lfdnav.__version__}: {n} episodes of the {policy_name} policy on the lfdnav "
            f"'{family}' map family ({env_id}, {n_routes} routes; settings: {setting_text}), rolled out in Rust "
            f"by lfdnav.rollouts: round r (episodes r*{n_routes} + i) is lfdnav.rollouts(policy, env, seed={seed} + r), "
            f"route i with sonar noise and slip seeded derive_seed({seed} + r, i) (each episode's seed and "
            f"options={{'route': i}} replay it). "
            f"Observations: float32 ({len(names)},) = {', '.join(names)} (d1..d8 sonar ranges in cells, "
            f"gr goal direction sector, dg goal distance, dr distance travelled). Actions: Discrete(8) = "
            f"{', '.join(ACTION_NAMES)}. Rewards: +10 goal, -10 collision, else progress along the expert's "
            f"cost-to-go minus 0.01 per step. Infos per observation: expert_action (the A* expert's label, -1 at "
            f"the last observation), executed_action (after slip, -1 at the first), pose (x, y, heading), "
            f"outcome (-1, then the index into {', '.join(OUTCOME_NAMES)}). ref_max_score: the expert's mean "
            f"return, ref_min_score: a seeded uniform random policy's, one episode per route.")
    extra = {"lfdnav_version": _lfdnav.__version__, "feature_names": names, "action_names": list(ACTION_NAMES),
             "outcome_names": list(OUTCOME_NAMES), "family": family, "policy": policy_name, "seed": seed,
             "episode_rule": "round r = lfdnav.rollouts(policy, env, seed=seed + r); episode r*R + i: route i, "
                             "noise and slip seeded derive_seed(seed + r, i)"}

    root = get_dataset_path()  # creates Minari's datasets folder if needed
    tmp = tempfile.mkdtemp(prefix=".lfdnav-tmp-", dir=root)
    gc_was_enabled = gc.isenabled()
    try:
        # Minari iterates the buffers once (MinariStorage.update_episodes takes an iterable);
        # the collector has nothing to find in these arrays, and pausing it saves ~10 %.
        gc.disable()
        with _datasets_path(tmp):
            built = minari.create_dataset_from_buffers(
                dataset_id, rounds, env=env, eval_env=env.spec, algorithm_name=algorithm_name or policy_name,
                author=author, author_email=author_email, code_permalink=code_permalink,
                ref_min_score=random_score, ref_max_score=expert_score, description=description,
                data_format=data_format, requirements=[f"lfdnav=={_lfdnav.__version__}"])
            built.storage.update_metadata(extra)
            del built
        with _datasets_path(str(root)):
            if namespace is not None and namespace not in list_local_namespaces():
                create_namespace(namespace)
        target.parent.mkdir(parents=True, exist_ok=True)
        old = os.path.join(tmp, ".old")
        if target.exists():
            os.rename(target, old)
        os.rename(os.path.join(tmp, dataset_id), target)
    finally:
        if gc_was_enabled:
            gc.enable()
        rounds.close()
        shutil.rmtree(tmp, ignore_errors=True)
        env.close()
    return minari.load_dataset(dataset_id)
