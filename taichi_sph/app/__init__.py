"""The interactive window: adapters (window.py), key bindings (controls.py), the loop (loop.py)."""

ROOM = 3  # with capacity 0 (automatic), the window holds this many times the scene's particles
WINDOW_SPARE_BOXES = 3  # the boxes the window's b key can drop (Simulation.drop_box)
