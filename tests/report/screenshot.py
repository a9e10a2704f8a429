"""Render a Snakemake report in headless Chromium: a screenshot, and the rendered DOM.

    python tests/report/screenshot.py results/report.html report.png \
        --result results/paper/figures/corner_overlay.png

With ``--result`` the report opens on that product, as if a reader had clicked it: the image
in the main pane and its caption in the side pane (the report is a single-page app, so a copy
of it is written beside the screenshot with one line of script appended that calls the app's own
view functions; the report itself is not changed). Needs Chromium (Debian: ``apt-get install
chromium``); ``--dom out.html`` also writes the rendered page's DOM.
"""

import argparse
import json
import shutil
import subprocess
import tempfile
from pathlib import Path

CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                 "--virtual-time-budget=15000"]


def chromium():
    """The Chromium executable, or None."""
    return shutil.which("chromium") or shutil.which("chromium-browser")


def _page(report, result, workdir):
    if result is None:
        return Path(report).resolve()
    # `app` and `results` are the report's globals (snakemake/report/html_reporter/template)
    show = (f"<script>window.addEventListener('load', () => setTimeout(() => {{"
            f"const p = {json.dumps(result)}; app.setView({{navbarMode: 'resultinfo', "
            f"content: 'img', contentPath: results[p].data_uri, resultPath: p}});"
            f"}}, 500));</script>")
    page = Path(workdir) / "report_view.html"
    page.write_text(Path(report).read_text() + show)
    return page


def render(report, png=None, dom=None, result=None, size=(1400, 1000), timeout_s=120):
    """Screenshot ``report`` (optionally opened on ``result``) to ``png`` and/or return its
    rendered DOM. Raises RuntimeError without Chromium, subprocess.TimeoutExpired if it hangs."""
    exe = chromium()
    if exe is None:
        raise RuntimeError("Chromium not found (Debian: apt-get install chromium)")
    with tempfile.TemporaryDirectory() as tmp:
        url = _page(report, result, tmp).as_uri()
        args = [exe, *CHROMIUM_ARGS, f"--window-size={size[0]},{size[1]}",
                f"--user-data-dir={tmp}/profile"]
        if png is not None:
            subprocess.run(args + [f"--screenshot={Path(png).resolve()}", url], check=True,
                           capture_output=True, timeout=timeout_s)
        out = subprocess.run(args + ["--dump-dom", url], check=True, capture_output=True,
                             text=True, timeout=timeout_s).stdout
    if dom is not None:
        Path(dom).write_text(out)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("report")
    parser.add_argument("png")
    parser.add_argument("--result", help="a product's path as the report lists it")
    parser.add_argument("--dom", help="also write the rendered DOM here")
    args = parser.parse_args()
    render(args.report, args.png, args.dom, args.result)


if __name__ == "__main__":
    main()
