"""The reference data's generators (Pinocchio, roboticstoolbox-python, scipy) and its stamp; run them from the
checkout's root as modules, e.g. `python -m tests.reference.make_core_reference`."""
