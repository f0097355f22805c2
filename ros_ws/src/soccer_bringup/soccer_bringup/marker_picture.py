"""Pictures of ``visualization_msgs/MarkerArray`` seen from above, as a 3D panel shows them.

Markers persist, as in RViz and Foxglove: an ADD draws or replaces (namespace, id) until it is
DELETEd or a DELETEALL clears everything, so a picture is of the markers on screen after an
array, not of the array alone. Cubes are drawn as rotated rectangles, cylinders and spheres as
discs, line lists and arrows as lines, text at its place; higher markers over lower ones.
"""

from __future__ import annotations

import math

from PIL import Image, ImageDraw
from visualization_msgs.msg import Marker, MarkerArray

BACKGROUND = (30, 30, 30)


def _yaw(marker: Marker) -> float:
    q = marker.pose.orientation
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


def _rgba(marker: Marker) -> tuple[int, int, int, int]:
    c = marker.color
    return tuple(round(255 * min(max(v, 0.0), 1.0)) for v in (c.r, c.g, c.b, c.a))


class MarkerPicture:
    """The markers on screen, kept across arrays, and pictures of them from above."""

    def __init__(self, extent: tuple[float, float, float, float] = (-5.6, 5.6, -3.6, 3.6),
                 pixels_per_metre: float = 60.0) -> None:
        """``extent`` is (x min, x max, y min, y max) of the frame shown, metres."""
        self.extent = extent
        self.scale = pixels_per_metre
        x0, x1, y0, y1 = extent
        self.size = (round((x1 - x0) * self.scale), round((y1 - y0) * self.scale))
        self.shown: dict[tuple[str, int], Marker] = {}

    def apply(self, array: MarkerArray) -> None:
        """Take one array's ADDs, DELETEs and DELETEALLs, in order."""
        for marker in array.markers:
            if marker.action == Marker.DELETEALL:
                self.shown.clear()
            elif marker.action == Marker.DELETE:
                self.shown.pop((marker.ns, marker.id), None)
            else:
                self.shown[marker.ns, marker.id] = marker

    def pixel(self, x: float, y: float) -> tuple[float, float]:
        """Where the point (x, y) of the frame (m) is in a picture (pixels from top left)."""
        x0, _, _, y1 = self.extent
        return (x - x0) * self.scale, (y1 - y) * self.scale

    def frame(self) -> Image.Image:
        """A picture (RGB) of the markers on screen now."""
        image = Image.new('RGBA', self.size, (*BACKGROUND, 255))
        for marker in sorted(self.shown.values(), key=lambda m: m.pose.position.z):
            layer = Image.new('RGBA', self.size, (0, 0, 0, 0))
            self._draw(ImageDraw.Draw(layer), marker)
            image = Image.alpha_composite(image, layer)
        return image.convert('RGB')

    def _draw(self, draw: ImageDraw.ImageDraw, m: Marker) -> None:
        colour, p = _rgba(m), m.pose.position
        if m.type == Marker.CUBE:
            c, s, hx, hy = math.cos(_yaw(m)), math.sin(_yaw(m)), m.scale.x / 2, m.scale.y / 2
            draw.polygon([self.pixel(p.x + dx * c - dy * s, p.y + dx * s + dy * c)
                          for dx, dy in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy))],
                         fill=colour)
        elif m.type in (Marker.CYLINDER, Marker.SPHERE):
            cx, cy = self.pixel(p.x, p.y)
            r = m.scale.x / 2 * self.scale
            draw.ellipse((cx - r, cy - r, cx + r, cy + r), fill=colour)
        elif m.type in (Marker.LINE_LIST, Marker.ARROW):
            width = max(1, round(m.scale.x * self.scale))
            pairs = zip(m.points[::2], m.points[1::2], strict=False)
            for a, b in pairs:
                draw.line((*self.pixel(p.x + a.x, p.y + a.y), *self.pixel(p.x + b.x, p.y + b.y)),
                          fill=colour, width=width)
        elif m.type == Marker.TEXT_VIEW_FACING:
            x, y = self.pixel(p.x, p.y)
            draw.text((x, y), m.text, fill=colour, anchor='mm')
