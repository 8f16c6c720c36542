"""The gallery's contact sheet as a browser shows it: every picture loads."""
import json
import re
import shutil
import subprocess

import pytest

from framework.gallery import run_gallery

BROWSER = next((shutil.which(name) for name in ("chromium", "chromium-browser", "google-chrome")
                if shutil.which(name)), None)
# Added to a copy of the page: on load, lists every image that did not decode.
CHECK = """<pre id="image-check"></pre><script>
window.addEventListener("load", () => {
  const images = Array.from(document.images);
  const broken = images.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.getAttribute("src"));
  document.getElementById("image-check").textContent = JSON.stringify({count: images.length, broken});
});
</script>"""


@pytest.mark.skipif(BROWSER is None, reason="no headless Chromium here (apt-get install chromium)")
def test_the_contact_sheet_has_no_broken_image_in_a_headless_browser(tmp_path):
    out = tmp_path / "gallery"
    assert run_gallery(out, (32, 24), 4, ["noon_horizon", "from_space"], html_page=True) == 0
    page = (out / "index.html").read_text(encoding="utf-8")
    (out / "checked.html").write_text(page.replace("</body>", CHECK + "</body>"), encoding="utf-8")
    dom = subprocess.run([BROWSER, "--headless", "--no-sandbox", "--disable-gpu", "--virtual-time-budget=10000",
                          "--dump-dom", (out / "checked.html").as_uri()],
                         capture_output=True, text=True, timeout=120).stdout
    found = re.search(r'<pre id="image-check">(.*?)</pre>', dom, re.S)
    assert found and found.group(1), dom[-2000:]
    check = json.loads(found.group(1).replace("&quot;", '"'))
    assert check["count"] == len(re.findall(r"<img ", page)) > 0
    assert check["broken"] == []
