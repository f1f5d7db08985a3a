"""A route: the paper's Figure 2 track

The prototype along the built-in route (floor, ramp up to the park slot, park, free floor,
engage, ramp down, the 0.3 m bend up to the ceiling and back): the traction margin and the
contact forces along the path, the segments numbered, failing stretches shaded.
"""

import upsidedown as ud
from upsidedown.route import builtin_route, evaluate_route, plot_route

result = evaluate_route(builtin_route(), ud.prototype(), resolution=0.5)
plot_route(result)
