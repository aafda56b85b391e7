"""fovgym's shipped data: scenarios (``scenarios/*.yaml``) and training recipes (``*.yaml``).

This folder is installed as the package ``fovgym.configs`` (see ``pyproject.toml``), so the
same files serve editable and wheel installs; read them through :mod:`fovgym.core.resources`.
"""
