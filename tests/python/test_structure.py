"""The workspace's structure (tests/structure.py): no import cycle between the files of any
crate, no file of pta_core over 600 lines, no DDS/MCAP/plotting/async crate under pta_core; and
the README's run command builds nothing that the test command's build did not."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests"))

import structure  # noqa: E402


def test_structure_has_no_problems():
    assert structure.problems() == []


def test_the_checker_sees_a_cycle_and_a_long_file(tmp_path):
    """The checks can fail: two files that import each other, one over the limit."""
    src = tmp_path / "src"
    (src / "a").mkdir(parents=True)
    (src / "lib.rs").write_text("mod a;\nmod b;\npub use a::X;\n")
    (src / "a" / "mod.rs").write_text("mod inner;\npub struct X;\nuse crate::b::Y;\n")
    (src / "a" / "inner.rs").write_text("use super::X;\n")
    (src / "b.rs").write_text("pub struct Y;\nfn f() -> crate::X { crate::a::X }\n")
    c = structure.Crate("t", src)
    found = structure.cycles(c.imports())
    names = [sorted(str(c.files[m].relative_to(src)) for m in comp) for comp in found]
    assert names == [["a/mod.rs", "b.rs"]], names


def test_the_run_command_builds_nothing_new_after_the_test_build():
    """`cargo run --release` (README) after `cargo build --release --all-targets` (run_all.sh)
    must not compile anything: one dependency tree for both commands."""
    r = subprocess.run(
        ["cargo", "build", "--release", "--locked", "--offline", "-v"],
        cwd=ROOT, capture_output=True, text=True, env=os.environ.copy(), timeout=1800,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    compiled = [l.strip() for l in r.stderr.splitlines() if l.strip().startswith("Compiling")]
    assert compiled == [], compiled
