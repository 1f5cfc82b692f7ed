# memsnav navigation configuration: a foot-mounted IMU recorded to a file, processed offline
# (memsnav navigate FILE --method zupt-ins --config foot-mounted-offline).
# An overlay on the built-in defaults (foot-mounted.yaml): the zero-velocity threshold is chosen from the
# recording itself (detector "auto", as foot-mounted-auto), and after the forward pass the track is
# smoothed backward (fixed-interval Rauch-Tung-Striebel, nav/rts_smoother.hpp), so every sample's
# position uses the stances on both sides of it. No ground truth is used. A unit in the field, which
# must report its position as it walks, keeps the causal defaults.
# PyShoe's 28 VICON trials: mean 2-D ARMSE 0.0545 m (auto alone 0.0574 m, causal default 0.0801 m,
# the publisher's per-trial-tuned SHOE 0.0557 m; docs/nav_ins.md).
description: foot-mounted, recorded file, offline (threshold from the recording, smoothed track)

smoother: rts           # none | rts (ins, zupt-ins on a recorded file)

detector:
  kind: auto            # zupt-ins on a recorded file (navigate, evaluate)
  threshold_floor: 0    # lowest candidate (statistic units); 0 = 10^2.75
  threshold_ceiling: 0  # highest candidate (statistic units); 0 = 10^7
