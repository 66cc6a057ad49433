"""A few named materials, for scenes built in Python and for the tests.

GOLD is the seed's gold (the classic OpenGL material table's values);
JADE likewise; BLUE_BACK is a distinct color for back faces.
"""

from __future__ import annotations

from .scene import Material

GOLD = Material(
    ambient=(0.25, 0.20, 0.07, 1.0),
    diffuse=(0.75, 0.61, 0.23, 1.0),
    specular=(0.63, 0.56, 0.37, 1.0),
    shininess=51.0,
)
JADE = Material(
    ambient=(0.135, 0.2225, 0.1575, 1.0),
    diffuse=(0.54, 0.89, 0.63, 1.0),
    specular=(0.316, 0.316, 0.316, 1.0),
    shininess=12.8,
)
BLUE_BACK = Material(
    ambient=(0.1, 0.1, 0.2, 1.0),
    diffuse=(0.2, 0.5, 0.9, 1.0),
    specular=(0.9, 0.9, 0.9, 1.0),
    shininess=20.0,
)
