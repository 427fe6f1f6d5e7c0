# Spinal segments of P 3.5 (C4 and T2 dropped); weights from P Table 3.3.
afferent_mapper:
  ros__parameters:
    segments: [C5, C6, C7, C8, T1]
