"""Pictures: the paper's recomputed figures, the control plots and the env's 3-D renderer.

Each module imports matplotlib itself (with the ``Agg`` backend where it writes files), so that
``import tripod`` does not.
"""
