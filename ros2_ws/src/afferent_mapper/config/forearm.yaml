# Spinal segments of P 3.5 (C4 and T2 dropped); weights from P Table 3.3, rows per muscle
# from the body file (spinal_row).
afferent_mapper:
  ros__parameters:
    body: forearm
    segments: [C5, C6, C7, C8, T1]
