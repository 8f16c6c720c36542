"""The gallery's contact sheet as a browser shows it: every picture loads, and none is cut off
by a window narrower than a row of every method."""
import json
import re
import shutil
import subprocess

import pytest

from framework.gallery import CAPTION_PX, run_gallery

BROWSER = next((shutil.which(name) for name in ("chromium", "chromium-browser", "google-chrome")
                if shutil.which(name)), None)
# Added to a copy of the page: on load, lists every image that did not decode.
CHECK = """<pre id="image-check"></pre><script>
window.addEventListener("load", () => {
  const images = Array.from(document.images);
  const broken = images.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.getAttribute("src"));
  const width = document.documentElement.clientWidth;
  const cut = images.filter(i => i.getBoundingClientRect().right > width).map(i => i.getAttribute("src"));
  document.getElementById("image-check").textContent = JSON.stringify(
    {count: images.length, broken, cut, width, scroll: document.documentElement.scrollWidth});
});
</script>"""
WINDOW = (640, 480)             # narrower than a row of the reference and every method


@pytest.mark.skipif(BROWSER is None, reason="no headless Chromium here (apt-get install chromium)")
def test_the_contact_sheet_has_no_broken_image_in_a_headless_browser(tmp_path):
    out = tmp_path / "gallery"
    assert run_gallery(out, (32, 24), 4, ["noon_horizon", "from_space"], html_page=True) == 0
    page = (out / "index.html").read_text(encoding="utf-8")
    (out / "checked.html").write_text(page.replace("</body>", CHECK + "</body>"), encoding="utf-8")
    dom = subprocess.run([BROWSER, "--headless", "--no-sandbox", "--disable-gpu", "--virtual-time-budget=10000",
                          f"--window-size={WINDOW[0]},{WINDOW[1]}", "--dump-dom", (out / "checked.html").as_uri()],
                         capture_output=True, text=True, timeout=120).stdout
    found = re.search(r'<pre id="image-check">(.*?)</pre>', dom, re.S)
    assert found and found.group(1), dom[-2000:]
    check = json.loads(found.group(1).replace("&quot;", '"'))
    assert check["count"] == len(re.findall(r"<img ", page)) > 0
    assert check["broken"] == []
    assert len(re.findall(r"<img ", page)) // 2 * CAPTION_PX > check["width"]       # a row is wider than the window
    assert check["cut"] == [] and check["scroll"] <= check["width"], check
