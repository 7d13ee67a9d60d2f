"""Screenshots of web pages (the ``viser`` viewer) in headless Chromium, and simple image statistics.

Used by the tests to check that a WebGL (three.js) scene is actually drawn, without a GPU or a
display: Chromium renders WebGL on the CPU (SwiftShader).

* :func:`find_chromium` -- the browser executable (``$TRIPOD_CHROMIUM``, else ``chromium``,
  ``chromium-browser`` or ``google-chrome`` on ``PATH``); on Debian ``apt-get install chromium``.
* :class:`BrowserPage` -- one headless tab driven over the DevTools protocol on a pipe
  (``--remote-debugging-pipe``, standard library only): open a URL (``http://...`` of a live
  viser server, or ``file://...`` of an exported page), capture it, change the scene, capture
  again; :func:`screenshot` does one open and one capture.
* :func:`image_stats`, :func:`images_differ` -- is anything drawn, did two pictures change.

Units: image sizes and coordinates in pixels; boxes as fractions of the width/height, with
(0, 0) the top-left corner; times in seconds; pixel values and tolerances in 8-bit levels
(0..255 per channel).

How a capture waits: it polls, one screenshot every 0.5 s, until something is drawn in the
region of interest and (for a still scene) the same picture comes twice in a row. Chromium's
own ``--screenshot`` fires at the ``load`` event, before viser's websocket has connected (a white
page); with ``--virtual-time-budget`` it came back blank once in a few runs on a loaded machine,
and a budget of 300 ms hung it. Measured on 2 busy cores: 15-20 s to the first drawn picture of
a viser page (script start-up, SwiftShader compiling the shaders), 3-4 s for a later capture in
the same tab.

Dependencies: the standard library, numpy, and matplotlib's PNG reader (``matplotlib.image.
imread``, which uses Pillow), both already required by tripod.
"""

from __future__ import annotations

import base64
import contextlib
import io
import json
import os
import pathlib
import select
import shutil
import signal
import subprocess
import tempfile
import time

import numpy as np

__all__ = ["CHROMIUM_FLAGS", "BrowserPage", "find_chromium", "screenshot", "load_rgb", "image_stats",
           "images_differ"]

#: Executable names looked up on ``PATH`` by :func:`find_chromium`, in order.
_NAMES = ("chromium", "chromium-browser", "google-chrome")

#: Flags for a headless screenshot as root in a container without GPU (Chromium 150):
#:  --no-sandbox: Chromium refuses to start as root with its sandbox ("Running as root without
#:     --no-sandbox is not supported").
#:  --use-angle=swiftshader --enable-unsafe-swiftshader: WebGL on the CPU. The automatic
#:     fallback to software WebGL is deprecated (a warning today, no WebGL later).
#:  --disable-dev-shm-usage: shared memory in /tmp, not /dev/shm (64 MB in a default Docker
#:     container, which crashes the GPU process; Debian's wrapper tries to add it when /dev/shm is
#:     small but its test can fail: "[: ...: unexpected operator").
#:  --hide-scrollbars, --mute-audio, --no-first-run, --no-default-browser-check: quieter and a
#:     stable picture.
CHROMIUM_FLAGS = (
    "--headless=new",
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-dev-shm-usage",
    "--hide-scrollbars",
    "--mute-audio",
    "--no-first-run",
    "--no-default-browser-check",
)


def find_chromium() -> str | None:
    """Path of a Chromium/Chrome executable, or ``None``.

    ``$TRIPOD_CHROMIUM`` (a path or a name on ``PATH``) wins when set; then ``chromium``,
    ``chromium-browser``, ``google-chrome`` on ``PATH``.
    """
    env = os.environ.get("TRIPOD_CHROMIUM")
    if env:
        return shutil.which(env) or (env if os.access(env, os.X_OK) else None)
    for name in _NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


def _tail(text: str, n: int = 20) -> str:
    """Last ``n`` lines of Chromium's stderr, without its harmless D-Bus complaints."""
    lines = [ln for ln in text.splitlines() if "dbus" not in ln.lower()]
    return "\n".join(lines[-n:])


class BrowserPage:
    """One headless Chromium tab driven over the DevTools protocol (``--remote-debugging-pipe``;
    standard library only): open a URL, then capture it as often as needed, e.g. before and
    after the scene changed.

    A capture polls: it takes a screenshot every ``poll`` s until ``ready(image)`` holds (default:
    anything drawn inside ``box`` and the same picture twice in a row, i.e. the scene has
    finished updating), so it neither returns a page that has not drawn yet nor waits longer than
    needed. Use as a context manager; :meth:`close` kills Chromium and its children.

    Args:
        width, height: Viewport, pixels (the PNG's size).
        chromium: Executable; :func:`find_chromium` when ``None``.
        extra_flags: More command-line flags, appended to :data:`CHROMIUM_FLAGS`.

    Raises:
        RuntimeError: no Chromium, or it died or did not answer (the message holds the end of
            its stderr).
    """

    def __init__(self, *, width: int = 900, height: int = 700, chromium: str | None = None,
                 extra_flags=()):
        exe = chromium or find_chromium()
        if exe is None:
            raise RuntimeError("no Chromium found: apt-get install chromium, or set TRIPOD_CHROMIUM")
        self.width, self.height = int(width), int(height)
        self._profile = tempfile.mkdtemp(prefix="tripod-chromium-")
        self._err = tempfile.TemporaryFile(mode="w+", errors="replace")
        # Chromium reads commands on fd 3 and writes answers on fd 4 (NUL-terminated JSON).
        to_child, self._send_fd = os.pipe()
        self._recv_fd, from_child = os.pipe()
        hi_in, hi_out = os.dup(to_child), os.dup(from_child)  # copies above 4 for the dup2s

        def _fds():
            os.dup2(hi_in, 3)
            os.dup2(hi_out, 4)

        cmd = [exe, *CHROMIUM_FLAGS, *extra_flags, "--remote-debugging-pipe",
               f"--user-data-dir={self._profile}",
               f"--window-size={self.width},{self.height}", "about:blank"]
        try:
            self._proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                          stderr=self._err, pass_fds=(3, 4), preexec_fn=_fds,  # noqa: PLW1509
                                          start_new_session=True)
        finally:
            for fd in (to_child, from_child, hi_in, hi_out):
                os.close(fd)
        self._buf = b""
        self._next_id = 0
        self._session = self._target = None
        try:
            self._call("Target.getTargets", browser=True)  # Chromium is up and answering
        except BaseException:
            self.close()
            raise

    # --- the protocol --------------------------------------------------------------------
    def _stderr(self) -> str:
        self._err.seek(0)
        return _tail(self._err.read())

    def _call(self, method: str, params: dict | None = None, timeout: float = 30.0, *,
              browser: bool = False) -> dict:
        self._next_id += 1
        msg = {"id": self._next_id, "method": method, "params": params or {}}
        if not browser:
            if self._session is None:
                raise RuntimeError("open a URL first (BrowserPage.open)")
            msg["sessionId"] = self._session
        os.write(self._send_fd, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            while b"\0" in self._buf:
                raw, self._buf = self._buf.split(b"\0", 1)
                reply = json.loads(raw)
                if reply.get("id") == self._next_id:
                    if "error" in reply:
                        raise RuntimeError(f"Chromium refused {method}: {reply['error']}")
                    return reply.get("result", {})
            left = deadline - time.monotonic()
            if left <= 0 or self._proc.poll() is not None:
                raise RuntimeError(f"Chromium did not answer {method} within {timeout} s "
                                   f"(exit code {self._proc.poll()}):\n{self._stderr()}")
            if select.select([self._recv_fd], [], [], min(left, 1.0))[0]:
                chunk = os.read(self._recv_fd, 1 << 20)
                if not chunk:
                    raise RuntimeError(f"Chromium closed the DevTools pipe during {method}:\n"
                                       f"{self._stderr()}")
                self._buf += chunk

    # --- pages and pictures --------------------------------------------------------------
    def open(self, url: str) -> None:
        """Load ``url`` (``http://...`` of a viser server or ``file:///...html``) in a new tab,
        closing the previous one (a tab opened blank and navigated to file:// swaps its renderer
        and loses the session: "Not attached to an active page")."""
        if self._target is not None:
            self._call("Target.closeTarget", {"targetId": self._target}, browser=True)
            self._session = self._target = None
        self._target = self._call("Target.createTarget",
                                  {"url": url},
                                  browser=True)["targetId"]
        self._session = self._call("Target.attachToTarget",
                                   {"targetId": self._target, "flatten": True},
                                   browser=True)["sessionId"]
        self._call("Emulation.setDeviceMetricsOverride",
                   {"width": self.width, "height": self.height, "deviceScaleFactor": 1,
                    "mobile": False})

    def grab(self) -> bytes:
        """The viewport now, as PNG bytes."""
        return base64.b64decode(self._call("Page.captureScreenshot", {"format": "png"})["data"])

    def capture(self, out_path, *, box=None, min_fraction: float = 0.05, min_std: float = 10.0,
                ready=None, stable: bool = True, timeout: float = 90.0,
                poll: float = 0.5) -> pathlib.Path:
        """Write the first stable picture that satisfies ``ready`` to ``out_path``; its path.

        Args:
            out_path: PNG to write (overwritten).
            box: Region that must show something (fractions ``(x0, y0, x1, y1)``): at least
                ``min_fraction`` of its pixels off the background and a standard deviation of
                its values of at least ``min_std`` levels (a scene still fading in is pale);
                ``None``: the whole picture.
            ready: Predicate on the (height, width, 3) uint8 image replacing that test.
            stable: Require the same picture twice in a row (``False`` for a page that
                animates, e.g. an exported replay playing: then two ready pictures in a row).
            timeout: Wall-clock limit, s.
            poll: Seconds between screenshots.

        Raises:
            RuntimeError: nothing ready within ``timeout`` (the last picture is still written, to
                look at).
        """
        out = pathlib.Path(out_path)
        def drawn(img):
            st = _stats(img, box)
            return st["fraction"] > min_fraction and st["std"] > min_std

        ready = ready or drawn
        deadline = time.monotonic() + timeout
        last, last_ready = None, False
        while True:
            png = self.grab()
            img = _decode(png)
            ok = bool(ready(img))
            if ok and (np.array_equal(img, last) if stable else last_ready):
                out.write_bytes(png)
                return out
            last, last_ready = img, ok
            if time.monotonic() > deadline:
                out.write_bytes(png)
                raise RuntimeError(f"the page drew nothing (stable: {stable}) in {box} within "
                                   f"{timeout} s "
                                   f"(last picture: {out}; {_stats(img, box)})")
            time.sleep(poll)

    def close(self) -> None:
        """Kill Chromium (with its GPU and renderer processes) and remove its profile."""
        proc = getattr(self, "_proc", None)
        if proc is not None and proc.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)
        for fd in (getattr(self, "_send_fd", None), getattr(self, "_recv_fd", None)):
            if fd is not None:
                with contextlib.suppress(OSError):
                    os.close(fd)
        self._send_fd = self._recv_fd = None
        self._err.close()
        shutil.rmtree(self._profile, ignore_errors=True)

    def __enter__(self) -> BrowserPage:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def screenshot(url: str, out_path, *, width: int = 900, height: int = 700, box=None,
               min_fraction: float = 0.05, min_std: float = 10.0, stable: bool = True,
               chromium: str | None = None, timeout: float = 90.0) -> pathlib.Path:
    """Open ``url`` in a new headless Chromium and write its first stable, non-blank picture to
    ``out_path`` (:meth:`BrowserPage.capture`); the PNG's path.

    Raises:
        RuntimeError: no Chromium, Chromium failed, or nothing drawn within ``timeout`` s.
    """
    with BrowserPage(width=width, height=height, chromium=chromium) as page:
        page.open(url)
        return page.capture(out_path, box=box, min_fraction=min_fraction, min_std=min_std,
                            stable=stable, timeout=timeout)


def _decode(png: bytes) -> np.ndarray:
    return _as_rgb(io.BytesIO(png))


def load_rgb(path) -> np.ndarray:
    """The image at ``path`` as a (height, width, 3) uint8 RGB array (alpha dropped)."""
    return _as_rgb(os.fspath(path))


def _as_rgb(source) -> np.ndarray:
    from matplotlib.image import imread  # noqa: PLC0415 -- keeps `import tripod.viz` light

    img = np.asarray(imread(source, format="png"))
    if img.ndim == 2:
        img = np.repeat(img[..., None], 3, axis=2)
    img = img[..., :3]
    if img.dtype != np.uint8:  # PNGs come as floats in [0, 1]
        img = np.clip(np.round(img * 255.0), 0, 255).astype(np.uint8)
    return img


def _crop(img: np.ndarray, box) -> np.ndarray:
    """``img`` inside ``box = (x0, y0, x1, y1)`` (fractions of width/height); all when ``None``."""
    if box is None:
        return img
    x0, y0, x1, y1 = (float(v) for v in box)
    if not (0.0 <= x0 < x1 <= 1.0 and 0.0 <= y0 < y1 <= 1.0):
        raise ValueError(f"box must be (x0, y0, x1, y1) fractions with x0 < x1, y0 < y1: {box}")
    h, w = img.shape[:2]
    r0, c0 = int(round(y0 * h)), int(round(x0 * w))
    r1, c1 = max(int(round(y1 * h)), r0 + 1), max(int(round(x1 * w)), c0 + 1)
    return img[r0:r1, c0:c1]


def _pack(img: np.ndarray) -> np.ndarray:
    """Colours of ``img`` (..., 3) uint8 as one int32 each, 0xRRGGBB (fast to count)."""
    c = img.reshape(-1, 3).astype(np.int32)
    return (c[:, 0] << 16) | (c[:, 1] << 8) | c[:, 2]


def image_stats(path, box=None, *, tol: int = 8) -> dict:
    """Statistics of the PNG at ``path``, inside ``box`` (fractions ``(x0, y0, x1, y1)``).

    The background is the most common colour of the *whole* image (viser's page is white).

    Returns:
        dict with ``width``, ``height`` (whole image, px), ``background`` ((r, g, b), 0..255),
        ``std`` and ``mean`` (of all channel values in the box, 0..255), ``fraction``
        (of the box's pixels whose colour differs from the background by more than ``tol``
        levels in some channel) and ``colours`` (number of distinct colours in the box).
    """
    return _stats(load_rgb(path), box, tol)


def _stats(img: np.ndarray, box=None, tol: int = 8) -> dict:
    codes, counts = np.unique(_pack(img), return_counts=True)
    code = int(codes[int(np.argmax(counts))])
    background = np.array([(code >> 16) & 255, (code >> 8) & 255, code & 255], dtype=np.uint8)
    sub = _crop(img, box)
    differs = np.abs(sub.astype(np.int16) - background.astype(np.int16)).max(axis=-1) > tol
    return {
        "width": int(img.shape[1]),
        "height": int(img.shape[0]),
        "background": tuple(int(c) for c in background),
        "std": float(sub.std()),
        "mean": float(sub.mean()),
        "fraction": float(differs.mean()),
        "colours": int(len(np.unique(_pack(sub)))),
    }


def images_differ(a, b, *, box=None, tol: int = 8) -> float:
    """Fraction of pixels (inside ``box``) whose colour differs by more than ``tol`` levels.

    ``a`` and ``b`` are PNG paths, or (height, width, 3) uint8 images as :meth:`BrowserPage.
    capture`'s ``ready`` predicate gets them, of the same size; ``box`` as in
    :func:`image_stats`.
    """
    ia, ib = (x if isinstance(x, np.ndarray) else load_rgb(x) for x in (a, b))
    if ia.shape != ib.shape:
        raise ValueError(f"images differ in size: {ia.shape[1::-1]} vs {ib.shape[1::-1]} px")
    da = _crop(ia, box).astype(np.int16)
    db = _crop(ib, box).astype(np.int16)
    return float((np.abs(da - db).max(axis=-1) > tol).mean())
