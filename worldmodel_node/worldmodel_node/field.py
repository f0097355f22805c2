"""The field's geometry, shared by everything that needs to know where the goals and walls are.

Field frame: origin at the centre spot, +x towards the opponent goal (the goal this robot scores
in), +y to the left; metres. Defaults: a RoboCup mid-size field around 2002.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class FieldConfig:
    """The walled field. Origin at the centre spot, +x towards the goal the learner attacks."""

    length: float = 9.0
    """Goal line to goal line, metres; the end walls stand on the goal lines."""
    width: float = 5.0
    """Side wall to side wall, metres."""
    goal_width: float = 2.0
    """Distance between the posts, metres."""
    goal_depth: float = 0.5
    """Depth of the goal box behind the goal line, metres."""
    wall_thickness: float = 0.5
    """Walls are this thick (outside the field) so that no fast ball tunnels through, metres."""

    @property
    def half_length(self) -> float:
        """Distance from the centre spot to a goal line, metres."""
        return self.length / 2

    @property
    def half_width(self) -> float:
        """Distance from the centre spot to a side wall, metres."""
        return self.width / 2

    @property
    def half_goal(self) -> float:
        """Distance from the goal's centre to a post, metres."""
        return self.goal_width / 2

    @property
    def opponent_goal(self) -> tuple[float, float]:
        """Centre of the goal this robot scores in, metres."""
        return (self.half_length, 0.0)

    @property
    def own_goal(self) -> tuple[float, float]:
        """Centre of the goal this robot defends, metres."""
        return (-self.half_length, 0.0)

    def nearest_inside(self, x: float, y: float) -> tuple[float, float]:
        """The point of the field or a goal box nearest to (x, y) (itself when inside), metres."""
        if self.inside(x, y):
            return x, y
        hl, hw, hg, depth = self.half_length, self.half_width, self.half_goal, self.goal_depth
        boxes = [(-hl, hl, -hw, hw), (hl, hl + depth, -hg, hg), (-hl - depth, -hl, -hg, hg)]
        points = [(min(max(x, x0), x1), min(max(y, y0), y1)) for x0, x1, y0, y1 in boxes]
        return min(points, key=lambda q: (q[0] - x) ** 2 + (q[1] - y) ** 2)

    def inside(self, x: float, y: float, margin: float = 0.0) -> bool:
        """True when (x, y) lies on the field or in a goal box, widened by ``margin`` metres."""
        if abs(y) <= self.half_width + margin and abs(x) <= self.half_length + margin:
            return True
        return (abs(y) <= self.half_goal + margin
                and abs(x) <= self.half_length + self.goal_depth + margin)
