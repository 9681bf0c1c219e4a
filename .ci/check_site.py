"""Open every page of the built site in headless Chromium; fail if maths does not render, if any
page requests a host other than this machine, or if an API-reference directive (``::: module``) was
left as text instead of being rendered by mkdocstrings.

    python .ci/check_site.py SITE_DIR
"""
from __future__ import annotations

import functools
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


def main(site: Path) -> int:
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
