"""The offline page: meshcat's scene tree kept in memory and written as one self-contained page.

:class:`OfflineWindow` stands in for meshcat's viewer window (the replay draws into
it); ``html()`` gives ``replay.html``, which renders from ``file://`` with no server.
"""

from __future__ import annotations

import base64
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import meshcat
import umsgpack
from meshcat.servers.tree import SceneTree, walk

from cogarch.viz.ids import anonymise_ids

__all__ = ["OfflineWindow"]

_MAIN_JS = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"


class OfflineWindow:
    """Stands in for meshcat's viewer window: keeps the scene tree as meshcat's server does.

    ``html()`` renders the tree as one self-contained page, the animation last so
    that it finds the objects it moves.
    """

    def __init__(self) -> None:
        self.tree = SceneTree()
        self.animation: bytes | None = None

    def send(self, command: Any) -> None:
        """Apply one meshcat command to the tree (the server's semantics)."""
        data = command.lower()
        kind = data["type"]
        if kind == "set_object":
            anonymise_ids(data)
        precision = "single" if kind == "set_animation" else "double"  # halves the page's tracks
        packed = umsgpack.packb(data, force_float_precision=precision)
        if kind == "set_animation":
            self.animation = packed
            return
        path = [p for p in data["path"].split("/") if p]
        if kind == "delete":
            if path:
                parent = _find(self.tree, path[:-1])
                parent.pop(path[-1], None)
            else:
                self.tree = SceneTree()
            return
        node = _find(self.tree, path)
        if kind == "set_object":
            node.object, node.properties = packed, []
        elif kind == "set_transform":
            node.transform = packed
        elif kind == "set_property":
            node.properties.append(packed)

    def html(self, fps: int = 30) -> str:
        """The scene as a page that renders from ``file://`` with no server.

        ``replay.html?frame=N`` pauses the animation (``fps`` frames a second) at frame N.
        """
        blobs: list[bytes] = []
        for node in walk(self.tree):
            if node.object is not None:
                blobs.append(node.object)
            blobs.extend(node.properties)
            if node.transform is not None:
                blobs.append(node.transform)
        if self.animation is not None:
            blobs.append(self.animation)
        main_js = _MAIN_JS.read_text(encoding="utf-8")
        commands = ",\n".join(f'"{base64.b64encode(b).decode("ascii")}"' for b in blobs)
        page = _PAGE.replace("{fps}", str(fps)).replace("{commands}", commands)
        return page.replace("{main}", main_js)


def _find(tree: Any, path: Sequence[str]) -> Any:
    node = tree
    for p in path:
        node = node[p]
    return node


_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>cogarch replay</title>
<style>body { margin: 0; } #meshcat-pane { width: 100vw; height: 100vh; overflow: hidden; }</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>{main}</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
var fps = {fps};
var loading = 0;  // objects still being parsed (textures load asynchronously)
const setObjectFromJson = viewer.set_object_from_json.bind(viewer);
const setObject = viewer.set_object.bind(viewer);
viewer.set_object_from_json = (path, json) => { loading += 1; setObjectFromJson(path, json); };
viewer.set_object = (path, object) => { setObject(path, object); loading -= 1; };
var commands = [
{commands}
];
for (const text of commands) {
  const bytes = Uint8Array.from(atob(text), c => c.charCodeAt(0));
  viewer.handle_command_bytearray(bytes);
}
// replay.html?frame=N: once every object is loaded, pause at frame N, draw it, and
// mark the page (title "frame N drawn", <html data-frame="N">) for whoever waits on it.
const wanted = parseInt(new URLSearchParams(location.search).get("frame"), 10);
function seekWhenLoaded() {
  if (loading > 0) {
    requestAnimationFrame(seekWhenLoaded);
    return;
  }
  viewer.animator.pause();
  viewer.animator.seek(wanted / fps + 1e-6);  // just past the key: a step track shows it
  const render = viewer.render.bind(viewer);
  viewer.render = () => {
    render();
    viewer.render = render;
    document.title = "frame " + wanted + " drawn";
    document.documentElement.dataset.frame = String(wanted);
  };
  viewer.set_dirty();
}
if (Number.isInteger(wanted) && wanted >= 0) {
  seekWhenLoaded();
}
</script>
</body>
</html>
"""
