- point: [0, 0, 0]
  normal: [0, 0, 1]
