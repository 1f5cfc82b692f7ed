# memsnav navigation configuration: a foot-mounted IMU recorded to a file, with the zero-velocity
# threshold chosen from the recording itself (memsnav navigate FILE --method zupt-ins --config foot-mounted-auto).
# An overlay on the built-in defaults (foot-mounted.yaml): only the detector changes. "auto" runs the
# zupt-ins filter once per candidate SHOE threshold (8 per decade from threshold_floor to
# threshold_ceiling) and keeps the one whose zero-velocity updates met the smallest velocity (cubic
# mean); no ground truth is used. Offline only: a unit in the field keeps the causal "adaptive".
# PyShoe's 28 VICON trials: mean 2-D ARMSE 0.0574 m against 0.0801 m with the default (docs/nav_ins.md).
description: foot-mounted, detector threshold chosen from the recording (offline)

detector:
  kind: auto            # zupt-ins on a recorded file (navigate, evaluate)
  threshold_floor: 0    # lowest candidate (statistic units); 0 = 10^2.75
  threshold_ceiling: 0  # highest candidate (statistic units); 0 = 10^7
