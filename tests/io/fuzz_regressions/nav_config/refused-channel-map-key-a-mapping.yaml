# a use¹'sai vgation settingsndow_samples: 8
channel_map:
 ? channe|s:
    t: "Time (s)"
    acc_x: "Acceleromroscope Z (degÿs):.dps"
