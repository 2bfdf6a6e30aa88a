"""The README's Python block, as a reader copies it: every name it uses is defined or imported
in it (no NameError), and its first part (demonstrations, estimators, environments) runs."""
import ast
import builtins
import pathlib
import re

import pytest

README = pathlib.Path(__file__).resolve().parents[3] / "README.md"


def _block():
    if not README.exists():
        pytest.skip("the repository's README.md is not beside this checkout")
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    assert len(blocks) == 1, "the README has one Python block"
    return blocks[0]


def _undefined(code):
    """Names read by ``code`` that it neither imports nor assigns before, nor are builtins."""
    defined, missing = set(dir(builtins)), []
    for stmt in ast.parse(code).body:
        for node in ast.walk(stmt):
            if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Load) and node.id not in defined:
                missing.append((node.id, node.lineno))
        for node in ast.walk(stmt):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                defined |= {(a.asname or a.name).split(".")[0] for a in node.names}
            elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
                defined.add(node.id)
    return missing


def test_every_name_of_the_block_is_defined():
    assert _undefined(_block()) == []
    assert _undefined("x = gymnasium.make('a')") == [("gymnasium", 1)], "the check finds a missing import"


def test_the_block_runs_up_to_the_protocols(monkeypatch, small_maps):
    pytest.importorskip("gymnasium")
    pytest.importorskip("sklearn")
    import lfdnav
    # Every line runs as written, on the small maps' training set (12 maps, 60 routes) instead of
    # the 600 maps: the fits of the full set are test_estimators' and test_demos' to check.
    small = lfdnav.MapSet.load(str(small_maps / "train"))
    monkeypatch.setattr(lfdnav, "training_maps", lambda: small)
    code = _block()
    # The last paragraph runs the protocols (minutes each); the rest runs as written.
    head = code[:code.index("results, models = lfdnav.reproduce(")]
    scope = {}
    exec(compile(head, str(README), "exec"), scope)
    assert scope["obs"].shape == (11,) and scope["envs"].num_envs == 256
    assert scope["env"].spec.id == "lfdnav/Maze-v0" and len(scope["trajs"]) == 80
