"""The page of a view: ``View``, its plotly figure, its self-contained HTML (plotly.js
embedded), its file and its display in Jupyter."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from trunk_kinematics._files import atomic_write_text

_INSTALL = "the viewer needs plotly: pip install trunk-kinematics[view]"
_Array = npt.NDArray[np.float64]

_TEMPLATE = "plotly_white"
_CONFIG = {"responsive": True, "displaylogo": False}
# plotly.js rejects the promise of an interrupted animation with no reason (the pause button,
# or the slider moved while playing); a button's rejection is never handled, so the browser
# would log "Uncaught (in promise) undefined". The interruption is what was asked for: such
# rejections, right after plotly says it interrupted an animation, are marked handled.
_QUIET_INTERRUPTIONS = """
var gd = document.getElementById('{plot_id}');
var interrupted = -Infinity;
gd.on('plotly_animationinterrupted', function () { interrupted = Date.now(); });
window.addEventListener('unhandledrejection', function (event) {
    if (event.reason === undefined && Date.now() - interrupted < 2000) event.preventDefault();
});
"""


def _require_plotly() -> Any:
    """``plotly.io``, or an ImportError that says how to install it."""
    try:
        import plotly.io as pio  # type: ignore[import-untyped]
    except ImportError as err:
        raise ImportError(f"{_INSTALL} ({err})") from err
    return pio


def _escape(text: str) -> str:
    """``text`` for HTML (plotly's titles take HTML tags)."""
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


class View:
    """An interactive 3-D view of a robot (made by ``view``).

    Shows inline in Jupyter (plotly's MIME type, or self-contained HTML); ``save(path)`` writes one
    self-contained HTML file. ``steps`` are the trajectory steps embedded as frames,
    ``positions`` (F, n+1, 3) the link ends drawn in them, ``total_steps`` the trajectory's
    length, and ``figure`` the plotly figure (``plotly.graph_objects.Figure``).
    """

    def __init__(
        self, spec: dict[str, Any], steps: npt.NDArray[np.int64], positions: _Array, total: int
    ) -> None:
        self._spec = spec
        self.steps = steps
        self.positions = positions
        self.total_steps = total

    @property
    def spec(self) -> dict[str, Any]:
        """The figure as plotly.js reads it: ``data``, ``layout`` and ``frames``."""
        return self._spec

    @property
    def figure(self) -> Any:
        """The view as a ``plotly.graph_objects.Figure``, to restyle or show with plotly (built
        and validated on each call: some seconds for thousands of frames)."""
        _require_plotly()
        import plotly.graph_objects as go  # type: ignore[import-untyped]

        spec = dict(self._spec)
        if "frames" in spec:
            # plotly.js takes a frame's trace type from the trace it updates; plotly.py wants it.
            kinds = [trace["type"] for trace in spec["data"]]
            spec["frames"] = [
                {
                    **frame,
                    "data": [
                        {"type": kinds[t], **one}
                        for t, one in zip(frame["traces"], frame["data"], strict=True)
                    ],
                }
                for frame in spec["frames"]
            ]
        figure = go.Figure(spec)
        figure.update_layout(template=_TEMPLATE)
        return figure

    def _themed(self) -> dict[str, Any]:
        """The spec with plotly's white template written out (plotly.js cannot look it up)."""
        pio = _require_plotly()
        template = pio.templates[_TEMPLATE].to_plotly_json()
        return {**self._spec, "layout": {**self._spec["layout"], "template": template}}

    def _html(self, full_html: bool) -> str:
        pio = _require_plotly()
        html: str = pio.to_html(
            self._themed(),
            include_plotlyjs=True,
            include_mathjax=False,
            full_html=full_html,
            auto_play=False,
            validate=False,
            div_id=None if not full_html else "trunk-kinematics-view",
            default_height="100vh" if full_html else "640px",
            config=_CONFIG,
            post_script=_QUIET_INTERRUPTIONS,
        )
        return html

    def to_html(self) -> str:
        """The view as one self-contained HTML page (plotly.js embedded, no network needed)."""
        html = self._html(full_html=True)
        title = self._spec["layout"]["meta"]["title"]
        escaped = _escape(title)
        extra = f"<title>{escaped}</title><style>html, body {{ margin: 0; }}</style>"
        return html.replace("<head>", f"<head>\n    {extra}", 1)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the view to ``path`` (.html or .htm), one self-contained file; return it."""
        if not isinstance(path, str | os.PathLike) or str(path) == "":
            raise ValueError(f"path: expected a non-empty str or os.PathLike, got {path!r}")
        out = Path(path)
        if out.suffix.lower() not in (".html", ".htm"):
            raise ValueError(f"path: {out}: expected an .html file name")
        atomic_write_text(out, self.to_html())
        return out

    def _repr_mimebundle_(self, include: Any = None, exclude: Any = None) -> dict[str, Any]:
        """Jupyter's display: plotly's own MIME type (JupyterLab, VS Code) and, for front ends
        without plotly's extension, a self-contained HTML fragment."""
        return {
            "application/vnd.plotly.v1+json": {**self._themed(), "config": _CONFIG},
            "text/html": self._html(full_html=False),
        }

    def __repr__(self) -> str:
        return f"View({len(self.steps)} of {self.total_steps} steps)"
