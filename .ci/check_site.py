"""Check the built site: numbers from runs, then every page in headless Chromium.

1. Numbers: a page whose front matter says ``check_numbers: true`` may state a result-like number
   (a decimal with two or more significant digits, a power of ten, a per cent) only where the build put
   a value from a run (``{{ lessonN/... }}``, listed in the site's ``primer-numbers.json``) or where the
   page's front matter lists it under ``constants`` (inputs, the paper's values, equation constants).
   Code and code blocks are not read. Lessons 1–7 opt in now; a page opts in with one line. The tables
   of the benchmarks page (``{{ benchmarks/NAME }}``) come from the committed measurement files: they
   are made again here from ``benchmarks/results/*.json`` and must equal what the build put in the page
   (a page built from other or older files fails).
2. Browser: fail if maths does not render, if any page requests a host other than this machine, or if
   an API-reference directive (``::: module``) was left as text instead of being rendered by mkdocstrings.

    python .ci/check_site.py SITE_DIR
"""
from __future__ import annotations

import collections
import functools
import html as htmllib
import http.server
import json
import re
import shutil
import subprocess
import sys
import tempfile
import threading
from pathlib import Path
from urllib.parse import urlparse

ROOT = Path(__file__).resolve().parents[1]

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--virtual-time-budget=15000", "--run-all-compositor-stages-before-draw"]


def page_request_hosts(netlog: Path, origin: str) -> set:
    """Hosts of the requests that the page itself started (initiator = our origin); the browser's
    own background traffic (update checks and the like) is not the page's and is left out."""
    hosts = set()
    if not netlog.exists():
        return hosts
    text = netlog.read_text(errors="replace")
    try:
        log = json.loads(text)
    except json.JSONDecodeError:      # a log cut short when the browser exits: close its event list
        try:
            log = json.loads(text.rstrip().rstrip(",") + "]}")
        except json.JSONDecodeError:
            return {"<unreadable net log>"}
    for event in log.get("events", []):
        params = event.get("params") or {}
        url, initiator = params.get("url"), params.get("initiator", "")
        if url and (initiator.startswith(origin) or url.startswith(origin)):
            host = urlparse(url).hostname
            if host:
                hosts.add(host)
    return hosts


NUMBER = re.compile(r"(?<![\w.])10\^\{?[-−]?\d+\}?|"
                    r"(?<![\w.])[-+−]?\d+(?:\.\d+)?(?:(?:\s*\\times\s*|\s*×\s*)10\^\{?[-−]?\d+\}?|e[-+]?\d+)?"
                    r"(?:\s*%)?")


def result_like(token: str) -> bool:
    """A number a page could only know from a run: two or more significant digits after a decimal point,
    a power of ten or a per cent (integers such as "Eq 8", "M1", "60×16" are not)."""
    t = token.strip()
    if "%" in t or "10^" in t or re.search(r"\de[-+]?\d", t):
        return True
    if "." not in t:
        return False
    digits = re.sub(r"[^0-9]", "", t).lstrip("0")
    return len(digits) >= 2


def number_tokens(text: str) -> list:
    """The result-like numbers of a text, normalised (spaces, the minus sign)."""
    return [re.sub(r"\s+", "", m.group(0)).replace("−", "-").lstrip("+") for m in NUMBER.finditer(text)
            if result_like(m.group(0))]


def page_text(html: str) -> str:
    """The article of a built page as text, without code, scripts, tags or the headings' permalinks."""
    m = re.search(r"<article[^>]*>(.*)</article>", html, re.S)
    body = m.group(1) if m else html
    body = re.sub(r"<(pre|code|script|style)\b.*?</\1>", " ", body, flags=re.S)
    body = re.sub(r"<[^>]+>", " ", body)
    return htmllib.unescape(body)


def benchmark_tables_differ(tables: dict, folder: Path | None = None) -> list:
    """The names of the benchmark tables (``{{ benchmarks/NAME }}`` → the markdown the build put in the page)
    that ``benchmarks/page.py`` does not make again, identically, from the measurement files in ``folder``
    (default: this checkout's ``benchmarks/results``)."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("primer_benchmarks_page_check", ROOT / "benchmarks" / "page.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    folder = folder or bench.RESULTS
    differ = []
    for name, text in tables.items():
        try:
            same = bench.markdown(name, folder) == text
        except ValueError:
            same = False
        if not same:
            differ.append(name)
    return differ


def check_numbers(site: Path, results: Path | None = None) -> list:
    """Pages that hold a result-like number no run produced (and that the page does not declare), and pages
    whose benchmark tables are not those of the measurement files (``results``: default, this checkout's)."""
    manifest_path = site / "primer-numbers.json"
    if not manifest_path.exists():
        return ["primer-numbers.json missing: the site was not built with mkdocs_hooks.py"]
    failures = []
    for url, entry in json.loads(manifest_path.read_text()).items():
        if not entry["check"]:
            continue
        page = site / (url if url.endswith(".html") else url.rstrip("/") + "/index.html")
        found = collections.Counter(number_tokens(page_text(page.read_text(errors="replace"))))
        allowed = collections.Counter()
        for v in entry["values"]:
            allowed.update(number_tokens(v))
        for c in entry["constants"]:
            allowed.update({t: 10**6 for t in number_tokens(c)})    # a constant may recur
        stray = found - allowed
        stale = benchmark_tables_differ(entry["benchmarks"], results) if entry.get("benchmarks") else []
        problems = (["typed by hand: " + ", ".join(sorted(stray))] if stray else []) + \
                   (["not made from benchmarks/results: " + ", ".join(stale)] if stale else [])
        status = "; ".join(problems) or "ok"
        print(f"  {entry['source']:30s} {sum(found.values()):3d} numbers, {len(entry['values']):3d} from runs  {status}")
        if stray or stale:
            failures.append(entry["source"])
    return failures


def main(site: Path) -> int:
    print("check_site: numbers from runs")
    number_failures = check_numbers(site)
    rc = browser_check(site)
    return 1 if number_failures or rc else 0


def browser_check(site: Path) -> int:
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        print("check_site: chromium not found, browser check NOT run")
        return 0
    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    handler = functools.partial(Quiet, directory=str(site))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    port = server.server_address[1]
    failures = []
    pages = sorted(p for p in site.rglob("*.html") if p.name != "404.html")
    for page in pages:
        rel = page.relative_to(site).as_posix()
        url = f"http://127.0.0.1:{port}/{rel}"
        html = page.read_text(errors="replace")
        with tempfile.TemporaryDirectory() as tmp:
            netlog = Path(tmp) / "net.json"
            proc = subprocess.run([browser, *FLAGS, f"--user-data-dir={tmp}/profile", f"--log-net-log={netlog}",
                                   "--dump-dom", url], capture_output=True, text=True, timeout=120)
            dom = proc.stdout
            hosts = page_request_hosts(netlog, f"http://127.0.0.1:{port}")
        remote = sorted(h for h in hosts if h not in ("127.0.0.1", "localhost"))
        has_math = 'class="arithmatex"' in html
        rendered = "mjx-container" in dom
        raw_directive = re.search(r"<p>:::\s", html) is not None
        status = "ok"
        if proc.returncode != 0 or not dom.strip():
            status = f"browser failed ({proc.returncode})"
        elif raw_directive:
            status = "API directive (:::) not rendered"
        elif remote:
            status = f"requests remote hosts {remote}"
        elif has_math and not rendered:
            status = "maths not rendered"
        print(f"  {rel:40s} maths={'yes' if has_math else 'no ':3s} {status}")
        if status != "ok":
            failures.append(rel)
    server.shutdown()
    print(f"check_site: {len(pages) - len(failures)} of {len(pages)} pages ok")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1])))
