"""The site's machinery: one registry of lessons, outputs cached by the code they ran, numbers from runs."""
import json
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / ".ci"))
sys.path.insert(0, str(ROOT))

import check_site  # noqa: E402
import mkdocs_hooks  # noqa: E402
from primer import registry  # noqa: E402


def test_registry_finds_every_lesson_and_the_readme_lists_them():
    numbers = [l.number for l in registry.lessons()]
    assert numbers == list(range(1, len(numbers) + 1)) and len(numbers) >= 7
    table = re.findall(r"^\| (\d+) \| `primer\.lesson(\d+)` \|", (ROOT / "README.md").read_text(), re.M)
    assert [int(a) for a, _ in table] == numbers, "README's lesson table must list the registry's lessons"
    for l in registry.lessons():
        assert l.title and "—" not in l.title
        assert (ROOT / "lessons" / l.page).exists()
    with pytest.raises(ValueError, match="lesson = 'lesson99' is not allowed"):
        registry.get("lesson99")


def test_format_value():
    f = mkdocs_hooks.format_value
    assert f(0.2573, ".0P") == "26 %" and f(0.521, "+.0P") == "+52 %" and f(0.00094, ".2gP") == "0.094 %"
    assert f(4.05e-9, ".0L") == "4\\times10^{-9}" and f(1e-10, ".0L") == "10^{-10}" and f(1.175e-4, ".1L") == "1.2\\times10^{-4}"
    assert f(3.33333, ".3f") == "3.333" and f(7, None) == "7" and f("M1", None) == "M1"


def test_cache_follows_the_recorded_code(tmp_path):
    out = tmp_path / "lesson1"
    lesson = registry.get(1)
    assert not registry.cached(lesson, out)
    assert registry.run_cached(lesson, out) is True           # runs in a fresh process, writes the stamp
    stamp = json.loads((out / registry.STAMP).read_text())
    assert "primer/lesson1.py" in stamp["files"] and "primer/analytic.py" in stamp["files"]
    assert not any(f.startswith("primer/coupling") or f.startswith("primer/fem") for f in stamp["files"])
    assert registry.cached(lesson, out) and registry.run_cached(lesson, out) is False
    assert not registry.cached(lesson, out, quick=False)       # other settings, other outputs
    stamp["files"].append("primer/no_such_module.py")          # a file that is gone: not cached
    (out / registry.STAMP).write_text(json.dumps(stamp))
    assert not registry.cached(lesson, out)
    results = registry.load_results(out)
    assert results["figure_data"]["rates"].shape == (11,)
    assert lesson.summary(results)[0]["mesh"] == "exact"


def _site(tmp_path, text, values, constants=()):
    (tmp_path / "p").mkdir(parents=True)
    (tmp_path / "p" / "index.html").write_text(f"<html><nav>1.234</nav><article>{text}</article></html>")
    (tmp_path / "primer-numbers.json").write_text(json.dumps(
        {"p/": {"source": "p.md", "check": True, "values": values, "constants": list(constants)}}))
    return tmp_path


def test_check_numbers_fails_on_a_hand_typed_result(tmp_path):
    text = ("<p>T = \\(5.301\\times10^{-7}\\) N m, error 4.6 %, order 2.00 on M1 (Eq 8, 60×16 cells), "
            "n = 0.3, paper 0.15 %</p><pre><code>x = 1.2345</code></pre>")
    ok = _site(tmp_path / "a", text, ["5.301\\times10^{-7}", "4.6 %", "2.00"], ["0.15 %"])
    assert check_site.check_numbers(ok) == []
    bad = _site(tmp_path / "b", text, ["5.301\\times10^{-7}", "4.6 %"], ["0.15 %"])     # 2.00 typed by hand
    assert check_site.check_numbers(bad) == ["p.md"]
    assert check_site.number_tokens("10^{-10}, 2.2e-16, +52 %, 21 %, 3") == ["10^{-10}", "2.2e-16", "52%", "21%"]


def test_home_page_lists_the_registry_lessons():
    listed = re.findall(r"^\| \[(\d+) · [^]]+\]\(lesson(\d+)\.md\)", (ROOT / "lessons" / "index.md").read_text(), re.M)
    assert [int(a) for a, _ in listed] == [l.number for l in registry.lessons()]


def test_site_adopts_only_outputs_stamped_by_the_same_code(tmp_path):
    """PRIMER_SITE_FROM: a stamped lesson folder (as `primer reproduce` leaves it) is copied; one whose
    stamp no longer matches the code (here: a wrong key) or has no stamp is not."""
    import json

    from primer import registry
    lesson = registry.get(1)
    src = tmp_path / "run" / lesson.name
    src.mkdir(parents=True)
    (src / "results.json").write_text("{}")
    (src / "figure.png").write_bytes(b"png")
    registry.write_stamp(1, src)
    assert registry.adopt(lesson, src, tmp_path / "site" / lesson.name)
    assert (tmp_path / "site" / lesson.name / "figure.png").read_bytes() == b"png"
    stamp = src / registry.STAMP
    data = json.loads(stamp.read_text())
    stamp.write_text(json.dumps(data | {"key": "0" * 64}))
    assert not registry.adopt(lesson, src, tmp_path / "stale")
    assert not (tmp_path / "stale").exists()
    stamp.unlink()
    assert not registry.adopt(lesson, src, tmp_path / "unstamped")
