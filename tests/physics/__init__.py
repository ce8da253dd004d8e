"""The physics of the FMUs against independent references: Pinocchio, roboticstoolbox-python, scipy, hand-derived
values (free falls, closed loops, the controller's trajectory, poles and presets)."""
