"""scikit-learn compatible classifiers backed by lfdnav's Rust learners.

They follow scikit-learn's conventions (``fit`` returns ``self``; ``predict``, ``predict_proba``,
``classes_``, ``n_features_in_``, ``get_params``/``set_params``, pickling) and inherit from
``sklearn.base.BaseEstimator``/``ClassifierMixin`` when scikit-learn is installed (a small
fallback otherwise), so they work in ``cross_val_score``, ``GridSearchCV`` and ``Pipeline``.

Constructor arguments are the Rust learner's string-keyed hyper-parameters (see
``lfdnav._lfdnav.NativeModel.defaults(kind)``); ``random_state`` (an int, a
``numpy.random.RandomState`` or ``None`` = 0) seeds the fit, so the same seed gives the same model.
Features are used as float32. Labels may be any sortable values: ``classes_`` holds them sorted,
and the Rust model sees their indices ``0..K-1``.
"""
from __future__ import annotations

import inspect
from typing import Any, Dict, List, Optional, Sequence, Tuple

import threading
import weakref

import numpy as np

from . import _lfdnav

try:  # scikit-learn is optional
    from sklearn.base import BaseEstimator, ClassifierMixin, clone
    from sklearn.utils.multiclass import check_classification_targets
    from sklearn.utils.validation import check_is_fitted

    try:
        from sklearn.utils.validation import validate_data as _sk_validate_data
    except ImportError:  # scikit-learn < 1.6
        _sk_validate_data = None
    HAVE_SKLEARN = True
except ImportError:  # pragma: no cover - exercised only without scikit-learn
    HAVE_SKLEARN = False
    _sk_validate_data = None

    class BaseEstimator:  # type: ignore[no-redef]
        """Minimal stand-in: parameters are the ``__init__`` keyword arguments."""

        @classmethod
        def _get_param_names(cls) -> List[str]:
            sig = inspect.signature(cls.__init__)
            return sorted(p.name for p in sig.parameters.values() if p.name != "self" and p.kind != p.VAR_KEYWORD)

        def get_params(self, deep: bool = True) -> Dict[str, Any]:
            return {k: getattr(self, k) for k in self._get_param_names()}

        def set_params(self, **params: Any) -> "BaseEstimator":
            valid = self._get_param_names()
            for k, v in params.items():
                if k not in valid:
                    raise ValueError(f"invalid parameter {k!r} for {type(self).__name__}; valid: {valid}")
                setattr(self, k, v)
            return self

        def __repr__(self) -> str:
            args = ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
            return f"{type(self).__name__}({args})"

    class ClassifierMixin:  # type: ignore[no-redef]
        """``score`` = accuracy."""

        _estimator_type = "classifier"

        def score(self, X: Any, y: Any, sample_weight: Any = None) -> float:
            y = np.asarray(y)
            pred = self.predict(X)
            if sample_weight is None:
                return float(np.mean(pred == y))
            w = np.asarray(sample_weight, dtype=float)
            return float(np.sum(w * (pred == y)) / np.sum(w))

    def clone(estimator: Any) -> Any:  # type: ignore[no-redef]
        return type(estimator)(**estimator.get_params(deep=False))

    def check_classification_targets(y: Any) -> None:  # type: ignore[no-redef]
        if np.asarray(y).dtype.kind == "f" and not np.all(np.mod(y, 1) == 0):
            raise ValueError("Unknown label type: continuous targets; a classifier needs class labels")

    def check_is_fitted(estimator: Any, attributes: Any = None) -> None:  # type: ignore[no-redef]
        if getattr(estimator, "_native", None) is None:
            raise NotFittedError(f"This {type(estimator).__name__} instance is not fitted yet; call fit first.")


try:
    from sklearn.exceptions import NotFittedError
except ImportError:  # pragma: no cover

    class NotFittedError(ValueError, AttributeError):  # type: ignore[no-redef]
        """Raised when predicting with an estimator that has not been fitted."""


def _to_param(value: Any) -> str:
    """A Python hyper-parameter value in the Rust learner's string syntax."""
    if value is None:
        return "none"
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, str):
        return value
    raise _lfdnav.InvalidParameterError(f"unsupported hyper-parameter value {value!r} ({type(value).__name__})")


#: Rust hyper-parameters read as floats in Python (the others: ints, booleans, text, ``None``).
_FLOAT_PARAMS = frozenset({"learning_rate", "lambda", "gamma", "min_child_weight", "subsample",
                           "colsample_bytree", "base_score"})


def _from_param(key: str, text: str) -> Any:
    """A Rust learner's default (string syntax) as the Python value of its keyword: ``none`` and
    ``all`` (every feature) are ``None``, ``true``/``false`` booleans, numbers ints or floats."""
    if text in ("none", "all"):
        return None
    if text in ("true", "false"):
        return text == "true"
    if key in _FLOAT_PARAMS:
        return float(text)
    try:
        return int(text)
    except ValueError:
        return text


def _rust_defaults(kind: str, rename: Dict[str, str]) -> Dict[str, Any]:
    """The defaults of Rust learner ``kind`` (``NativeModel.defaults``) by their Python keyword
    names (``rename`` maps Python names to Rust ones): the one definition the constructors'
    defaults are read from, once, at import."""
    back = {rust: py for py, rust in rename.items()}
    return {back.get(k, k): _from_param(k, v) for k, v in _lfdnav.NativeModel.defaults(kind).items()}


_TREE = _rust_defaults("tree", {})
_RF = _rust_defaults("rf", {})
_BAG = _rust_defaults("bag", {})
_ADA = _rust_defaults("ada", {})
_BOOSTING = _rust_defaults("xgb", {"reg_lambda": "lambda"})


def _seed_of(random_state: Any) -> int:
    if random_state is None:
        return 0
    if isinstance(random_state, (int, np.integer)) and not isinstance(random_state, bool):
        return int(random_state) & 0xFFFF_FFFF_FFFF_FFFF
    if isinstance(random_state, np.random.RandomState):
        return int(random_state.randint(0, 2**31 - 1))
    if isinstance(random_state, np.random.Generator):
        return int(random_state.integers(0, 2**63 - 1))
    raise ValueError(f"random_state must be None, an int or a numpy RandomState/Generator, not {random_state!r}")


def _check_X_plain(X: Any, n_features: Optional[int], name: str) -> np.ndarray:
    """Validation used without scikit-learn."""
    if hasattr(X, "toarray") or type(X).__module__.startswith("scipy.sparse"):
        raise TypeError("sparse input is not supported; pass a dense array (X.toarray())")
    try:
        X = np.asarray(X, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"X must be numeric: {e}") from None
    if X.ndim != 2:
        raise ValueError(f"Expected 2D array, got {X.ndim}D array instead; reshape your data")
    if X.shape[0] == 0 or X.shape[1] == 0:
        raise ValueError(f"Found array with shape {X.shape}; at least one row and one feature are required")
    if not np.all(np.isfinite(X)):
        raise ValueError("Input X contains NaN or infinity")
    if n_features is not None and X.shape[1] != n_features:
        raise ValueError(f"X has {X.shape[1]} features, but {name} is expecting {n_features} features as input.")
    return X


def _as_float32(X: np.ndarray) -> np.ndarray:
    with np.errstate(over="ignore"):  # an overflow becomes inf, reported below
        X32 = np.ascontiguousarray(X, dtype=np.float32)
    if not np.all(np.isfinite(X32)):
        raise ValueError("Input X contains values too large for float32 (the learners use float32 features)")
    return X32


_LOCKS: "weakref.WeakKeyDictionary[Any, threading.RLock]" = weakref.WeakKeyDictionary()
_LOCKS_GUARD = threading.Lock()


def _lock_of(estimator: Any) -> "threading.RLock":
    """The lock that makes one estimator's ``fit`` and its readers one at a time: a fit releases
    the interpreter while Rust works, so without it two threads fitting one estimator could leave
    one fit's ``classes_`` beside the other's model (``tests/test_estimators.py``). Kept outside
    the instance, so that cloning and pickling see only the estimator's own state."""
    with _LOCKS_GUARD:
        lock = _LOCKS.get(estimator)
        if lock is None:
            lock = _LOCKS[estimator] = threading.RLock()
        return lock


class _NativeClassifier(ClassifierMixin, BaseEstimator):
    """Common machinery: validation, label mapping, the native model, pickling, saving."""

    _kind: str = ""
    #: Fewest distinct labels the learner can fit.
    _min_classes: int = 1
    #: Python argument name → Rust key, where they differ.
    _rename: Dict[str, str] = {}

    # ---- validation -------------------------------------------------------------------------
    def _validate_X(self, X: Any, reset: bool) -> np.ndarray:
        if HAVE_SKLEARN:
            if _sk_validate_data is not None:
                X = _sk_validate_data(self, X, reset=reset, dtype=[np.float64, np.float32])
            else:  # pragma: no cover - old scikit-learn
                X = self._validate_data(X, reset=reset, dtype=[np.float64, np.float32])
        else:
            X = _check_X_plain(X, None if reset else self.n_features_in_, type(self).__name__)
            if reset:
                self.n_features_in_ = X.shape[1]
        return _as_float32(X)

    def _validate_Xy(self, X: Any, y: Any) -> Tuple[np.ndarray, np.ndarray]:
        if y is None:
            raise ValueError(f"{type(self).__name__} requires y to be passed, but the target y is None")
        if HAVE_SKLEARN:
            if _sk_validate_data is not None:
                X, y = _sk_validate_data(self, X, y, dtype=[np.float64, np.float32], y_numeric=False)
            else:  # pragma: no cover
                X, y = self._validate_data(X, y, dtype=[np.float64, np.float32])
            y = np.asarray(y)
        else:
            X = _check_X_plain(X, None, type(self).__name__)
            y = np.asarray(y)
            if y.ndim == 2 and y.shape[1] == 1:
                y = y.ravel()
            if y.ndim != 1 or y.shape[0] != X.shape[0]:
                raise ValueError(f"y must have one label per row of X: X has {X.shape[0]} rows, y shape {y.shape}")
            self.n_features_in_ = X.shape[1]
        check_classification_targets(y)
        return _as_float32(X), y

    # ---- parameters -------------------------------------------------------------------------
    def _rust_params(self) -> Dict[str, str]:
        out = {}
        for name in self._get_param_names():
            if name == "random_state":
                continue
            out[self._rename.get(name, name)] = _to_param(getattr(self, name))
        return out

    def _fit_native(self, X32: np.ndarray, y_idx: np.ndarray, n_classes: int) -> "_lfdnav.NativeModel":
        return _lfdnav.NativeModel.fit(
            self._kind, self._rust_params(), _seed_of(self.random_state), X32, y_idx.astype(np.int64), n_classes
        )

    # ---- scikit-learn API -------------------------------------------------------------------
    def fit(self, X: Any, y: Any) -> "_NativeClassifier":
        """Fits on ``X`` (n, k) and labels ``y`` (n,); returns ``self``. Safe to call from several
        threads on one estimator: the fits run one at a time and each leaves a consistent model."""
        with _lock_of(self):
            X32, y = self._validate_Xy(X, y)
            self.classes_, y_idx = np.unique(y, return_inverse=True)
            if len(self.classes_) < self._min_classes:
                raise ValueError(f"{type(self).__name__} needs at least {self._min_classes} classes; y has one "
                                 f"class ({self.classes_[0]!r})")
            self._native = self._fit_native(X32, y_idx.reshape(-1), len(self.classes_))
            return self

    def predict_proba(self, X: Any) -> np.ndarray:
        """Class probabilities, shape (n, len(classes_)), columns in ``classes_`` order."""
        with _lock_of(self):
            check_is_fitted(self, "_native")
            return self._native.predict_proba(self._validate_X(X, reset=False))

    def predict(self, X: Any) -> np.ndarray:
        """Predicted labels (values of ``classes_``)."""
        with _lock_of(self):
            check_is_fitted(self, "_native")
            return self.classes_[self._native.predict(self._validate_X(X, reset=False))]

    # ---- persistence ------------------------------------------------------------------------
    def save(self, path: str, *, sonar_range: Optional[float] = None) -> None:
        """Writes the fitted model as an lfdnav model file (``lfdnav predict``/``eval`` read it).
        The file holds class indices; they are actions when ``classes_`` is ``0..7``.

        A navigation policy's file records what it needs (``trained_on``): the sonar range its
        data was sensed with — ``sonar_range`` (``lfdnav.demos(sonar_range=...)``; default 10),
        or the one a loaded model or a protocol's model already records — and its feature set;
        ``lfdnav eval`` and :func:`lfdnav.evaluate` then run it on that range."""
        check_is_fitted(self, "_native")
        self._native.save(str(path), None if sonar_range is None else float(sonar_range))

    def to_json(self, *, sonar_range: Optional[float] = None) -> str:
        """The fitted model in lfdnav's JSON envelope, with the record :meth:`save` writes."""
        check_is_fitted(self, "_native")
        return self._native.to_json(None if sonar_range is None else float(sonar_range))

    def __getstate__(self) -> Dict[str, Any]:
        state = super().__getstate__() if hasattr(super(), "__getstate__") else self.__dict__.copy()
        state = dict(state)
        native = state.pop("_native", None)
        if native is not None:
            state["_native_json"] = native.to_json()
        return state

    def __setstate__(self, state: Dict[str, Any]) -> None:
        state = dict(state)
        text = state.pop("_native_json", None)
        if hasattr(super(), "__setstate__"):
            super().__setstate__(state)
        else:  # pragma: no cover
            self.__dict__.update(state)
        if text is not None:
            self._native = _lfdnav.NativeModel.from_json(text)


class DecisionTreeClassifier(_NativeClassifier):
    """A CART decision tree (lfdnav learner ``tree``)."""

    _kind = "tree"

    def __init__(self, *, criterion: str = _TREE["criterion"], max_depth: Optional[int] = _TREE["max_depth"], min_samples_split: int = _TREE["min_samples_split"],
                 min_samples_leaf: int = _TREE["min_samples_leaf"], max_features: Any = _TREE["max_features"], max_bins: int = _TREE["max_bins"],
                 random_state: Any = None) -> None:
        self.criterion = criterion
        self.max_depth = max_depth
        self.min_samples_split = min_samples_split
        self.min_samples_leaf = min_samples_leaf
        self.max_features = max_features
        self.max_bins = max_bins
        self.random_state = random_state


class RandomForestClassifier(_NativeClassifier):
    """A random forest (lfdnav learner ``rf``): bootstrap samples, √k features per split."""

    _kind = "rf"

    def __init__(self, n_estimators: int = _RF["n_estimators"], *, criterion: str = _RF["criterion"], max_depth: Optional[int] = _RF["max_depth"],
                 min_samples_split: int = _RF["min_samples_split"], min_samples_leaf: int = _RF["min_samples_leaf"], max_features: Any = _RF["max_features"],
                 bootstrap: bool = _RF["bootstrap"], max_bins: int = _RF["max_bins"], random_state: Any = None) -> None:
        self.n_estimators = n_estimators
        self.criterion = criterion
        self.max_depth = max_depth
        self.min_samples_split = min_samples_split
        self.min_samples_leaf = min_samples_leaf
        self.max_features = max_features
        self.bootstrap = bootstrap
        self.max_bins = max_bins
        self.random_state = random_state


class BaggingClassifier(_NativeClassifier):
    """Bagging of full trees (lfdnav learner ``bag``)."""

    _kind = "bag"

    def __init__(self, n_estimators: int = _BAG["n_estimators"], *, bootstrap: bool = _BAG["bootstrap"], criterion: str = _BAG["criterion"],
                 max_depth: Optional[int] = _BAG["max_depth"], min_samples_split: int = _BAG["min_samples_split"], min_samples_leaf: int = _BAG["min_samples_leaf"],
                 max_features: Any = _BAG["max_features"], max_bins: int = _BAG["max_bins"], random_state: Any = None) -> None:
        self.n_estimators = n_estimators
        self.bootstrap = bootstrap
        self.criterion = criterion
        self.max_depth = max_depth
        self.min_samples_split = min_samples_split
        self.min_samples_leaf = min_samples_leaf
        self.max_features = max_features
        self.max_bins = max_bins
        self.random_state = random_state


class AdaBoostClassifier(_NativeClassifier):
    """AdaBoost (SAMME) over shallow trees (lfdnav learner ``ada``; stumps by default)."""

    _kind = "ada"
    _min_classes = 2

    def __init__(self, n_estimators: int = _ADA["n_estimators"], *, learning_rate: float = _ADA["learning_rate"], max_depth: Optional[int] = _ADA["max_depth"],
                 criterion: str = _ADA["criterion"], min_samples_split: int = _ADA["min_samples_split"], min_samples_leaf: int = _ADA["min_samples_leaf"],
                 max_features: Any = _ADA["max_features"], max_bins: int = _ADA["max_bins"], random_state: Any = None) -> None:
        self.n_estimators = n_estimators
        self.learning_rate = learning_rate
        self.max_depth = max_depth
        self.criterion = criterion
        self.min_samples_split = min_samples_split
        self.min_samples_leaf = min_samples_leaf
        self.max_features = max_features
        self.max_bins = max_bins
        self.random_state = random_state


class GradientBoostingClassifier(_NativeClassifier):
    """Histogram gradient boosting with second-order (XGBoost-style) splits — the paper's "XGB"
    (lfdnav learner ``xgb``); defaults are XGBoost's."""

    _kind = "xgb"
    _rename = {"reg_lambda": "lambda"}

    def __init__(self, n_estimators: int = _BOOSTING["n_estimators"], *, learning_rate: float = _BOOSTING["learning_rate"], max_depth: int = _BOOSTING["max_depth"],
                 reg_lambda: float = _BOOSTING["reg_lambda"], gamma: float = _BOOSTING["gamma"], min_child_weight: float = _BOOSTING["min_child_weight"],
                 subsample: float = _BOOSTING["subsample"], colsample_bytree: float = _BOOSTING["colsample_bytree"], max_bins: int = _BOOSTING["max_bins"],
                 base_score: float = _BOOSTING["base_score"], random_state: Any = None) -> None:
        self.n_estimators = n_estimators
        self.learning_rate = learning_rate
        self.max_depth = max_depth
        self.reg_lambda = reg_lambda
        self.gamma = gamma
        self.min_child_weight = min_child_weight
        self.subsample = subsample
        self.colsample_bytree = colsample_bytree
        self.max_bins = max_bins
        self.base_score = base_score
        self.random_state = random_state


class VotingClassifier(_NativeClassifier):
    """A hard (majority of labels) or soft (mean of probabilities) vote over lfdnav estimators.

    ``estimators`` is a list of ``(name, estimator)`` pairs (as in scikit-learn) or of estimators;
    ``fit`` fits a clone of each, then the vote runs in Rust. ``weights`` optionally weighs them.
    """

    def __init__(self, estimators: Sequence[Any], *, voting: str = "hard",
                 weights: Optional[Sequence[float]] = None) -> None:
        self.estimators = estimators
        self.voting = voting
        self.weights = weights

    def _named(self) -> List[Tuple[str, Any]]:
        out = []
        for i, e in enumerate(self.estimators):
            name, est = e if isinstance(e, tuple) else (f"est{i}", e)
            if not isinstance(est, _NativeClassifier) or isinstance(est, VotingClassifier):
                raise TypeError(f"VotingClassifier members must be lfdnav base estimators; {name} is "
                                f"{type(est).__name__}")
            out.append((name, est))
        if not out:
            raise ValueError("VotingClassifier needs at least one estimator")
        return out

    def fit(self, X: Any, y: Any) -> "VotingClassifier":
        """Fits a clone of every member on ``(X, y)`` and composes the vote; returns ``self``."""
        with _lock_of(self):
            return self._fit_vote(X, y)

    def _fit_vote(self, X: Any, y: Any) -> "VotingClassifier":
        if self.voting not in ("hard", "soft"):
            raise ValueError(f"voting must be 'hard' or 'soft', not {self.voting!r}")
        named = self._named()
        X32, y = self._validate_Xy(X, y)
        self.classes_, y_idx = np.unique(y, return_inverse=True)
        y_idx = y_idx.reshape(-1)
        need = max(est._min_classes for _, est in named)
        if len(self.classes_) < need:
            raise ValueError(f"VotingClassifier members need at least {need} classes; y has one class "
                             f"({self.classes_[0]!r})")
        fitted = []
        for name, est in named:
            member = clone(est)
            member.classes_ = self.classes_
            member.n_features_in_ = X32.shape[1]
            member._native = member._fit_native(X32, y_idx, len(self.classes_))
            fitted.append((name, member))
        self.estimators_ = [m for _, m in fitted]
        self.named_estimators_ = dict(fitted)
        weights = None if self.weights is None else [float(w) for w in self.weights]
        self._native = _lfdnav.NativeModel.vote([m._native for m in self.estimators_], self.voting, weights)
        return self


class LoadedModel(_NativeClassifier):
    """A fitted model read from a file (``lfdnav train`` output, :meth:`save`, or real XGBoost's
    JSON): ``predict``/``predict_proba`` over classes ``0..n_classes-1``. It cannot be refitted."""

    def __init__(self, path: Optional[str] = None) -> None:
        self.path = path

    @classmethod
    def _wrap(cls, native: "_lfdnav.NativeModel", path: Optional[str]) -> "LoadedModel":
        m = cls(path=path)
        m._native = native
        m.classes_ = np.arange(native.n_classes)
        m.n_features_in_ = native.n_features
        return m

    @classmethod
    def load(cls, path: str) -> "LoadedModel":
        """Reads a model file (lfdnav's JSON envelope or a real XGBoost JSON model)."""
        return cls._wrap(_lfdnav.NativeModel.load(str(path)), str(path))

    @property
    def features(self) -> Optional[str]:
        """The feature set its file records (``"paper"``, ``"full"``, ...; ``None``: not recorded):
        the ``features=`` of the environment it drives."""
        return self._native.features

    @property
    def sonar_range(self) -> Optional[float]:
        """The sonar range in cells its file records (``None``: not recorded)."""
        return self._native.sonar_range

    @property
    def teacher(self) -> Optional[str]:
        """Who labelled the states it learned from (``"expert"``, ``"replan"``), when recorded."""
        return self._native.teacher

    def fit(self, X: Any, y: Any) -> "LoadedModel":
        raise NotImplementedError(f"{type(self).__name__} holds a model read from a file; fit an lfdnav "
                                  "estimator (e.g. GradientBoostingClassifier) instead")


class XGBoostModel(LoadedModel):
    """A classifier trained by real XGBoost, read from its JSON (``booster.save_model('m.json')``)."""

    @classmethod
    def load(cls, path: str) -> "XGBoostModel":
        """Reads an XGBoost JSON model file."""
        return cls._wrap(_lfdnav.NativeModel.load_xgboost(str(path)), str(path))  # type: ignore[return-value]


def load_model(path: str) -> LoadedModel:
    """Reads a model file written by ``lfdnav train``, by an estimator's ``save``, or by XGBoost."""
    return LoadedModel.load(path)
