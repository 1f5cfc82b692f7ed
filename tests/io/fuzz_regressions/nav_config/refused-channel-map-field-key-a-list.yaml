channel_map:
  acc_x:
    ? [column]
    : "a"
