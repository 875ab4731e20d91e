"""One hovering UAV (cone FOV, no dwell) above two known targets in its view, a block hiding
the second: the smallest world where a target in view is hidden (for the sensing tests and the
hidden-views analysis)."""

HIDDEN_TARGET_WORLD = """
dwell_time = 0.0
[workspace]
min = [0.0, 0.0, 0.0]
max = [40.0, 40.0, 20.0]
[[uavs]]
position = [20.0, 20.0, 10.0]
dynamics = "kinematic"
fov = { shape = "cone", half_angle = 0.5, range = 20.0 }
[[targets]]
position = [20.0, 20.0, 0.5]
known = true
[[targets]]
position = [22.0, 20.0, 0.5]
known = true
[[obstacles]]
position = [21.0, 20.0, 5.0]
shape = { kind = "cuboid", half_extents = [0.5, 0.5, 0.5] }
"""
