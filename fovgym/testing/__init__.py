"""Harnesses for fovgym's own tests and measurement scripts (``tests/``, ``scripts/``): not part
of the API users build on, and free to change between releases.

- :mod:`fovgym.testing.drift`: PyBullet and the batched motion model driven open loop side by side;
- :mod:`fovgym.testing.action_streams`: adversarial action streams for the RNA shield;
- :mod:`fovgym.testing.shield_check`: the RNA shield driven by those streams, with counts;
- :mod:`fovgym.testing.brute_force`: the best view by a dense whole-circle search, best_view's reference.
"""
