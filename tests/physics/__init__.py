"""The physics of the FMUs against independent references: Pinocchio, roboticstoolbox-python, scipy, hand-derived
values (free falls, the mechanical stops, closed loops, the controller's trajectory, pole placement, poles and
presets)."""
