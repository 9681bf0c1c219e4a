"""The reproduction report (index.html): the table and every lesson figure, linked relatively."""
from primer.report import write_html_report


def test_report_lists_rows_and_figures(tmp_path):
    (tmp_path / "lesson2").mkdir()
    (tmp_path / "lesson2" / "fig5_torque.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    rows = [["Fig 5", "Newtonian torque error, M3", "< 0.15 %", "0.0094 %", "ok"],
            ["Fig 7", "increase <φ>", "+5 %", "+0.09 %", "note"]]
    page = write_html_report(tmp_path, rows, {2: "Newtonian FEM"}, 12.0, "quick")
    text = page.read_text()
    assert page.name == "index.html"
    assert "<img src='lesson2/fig5_torque.png'" in text
    assert "reproduces the paper&#x27;s Fig 5" in text and "0.0094 %" in text
    assert "&lt;φ&gt;" in text          # escaped
    assert "http" not in text            # nothing remote
