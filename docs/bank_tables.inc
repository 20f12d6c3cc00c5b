..
   Written by scripts/bank_sizes.py; do not edit.

.. list-table:: LBC: release error against the optimum on 40 held-out goals, 1-3 m
   :header-rows: 1

   * - subject
     - policies
     - blend
     - worst angle (rad)
     - mean angle (rad)
     - worst velocity (rad/s)
     - mean velocity (rad/s)
     - worst miss (mm)
     - mean miss (mm)
   * - 70 kg, 1.70 m (default)
     - 2
     - LBC (lambda 1e4)
     - 0.0756
     - 0.0502
     - 3.486
     - 1.998
     - 0.9
     - 0.1
   * - 70 kg, 1.70 m (default)
     - 2
     - LBC best (lambda inf)
     - 0.0753
     - 0.0487
     - 3.328
     - 1.901
     - 0.8
     - 0.1
   * - 70 kg, 1.70 m (default)
     - 3
     - LBC (lambda 1e4)
     - 0.0432
     - 0.0178
     - 2.312
     - 0.641
     - 0.8
     - 0.1
   * - 70 kg, 1.70 m (default)
     - 3
     - LBC best (lambda inf)
     - 0.0434
     - 0.0173
     - 2.107
     - 0.619
     - 0.9
     - 0.1
   * - 70 kg, 1.70 m (default)
     - 5
     - LBC (lambda 1e4)
     - 0.0091
     - 0.0025
     - 1.777
     - 0.267
     - 0.9
     - 0.1
   * - 70 kg, 1.70 m (default)
     - 5
     - LBC best (lambda inf)
     - 0.0099
     - 0.0025
     - 1.635
     - 0.258
     - 1.4
     - 0.1
   * - 70 kg, 1.70 m (default)
     - 9
     - LBC (lambda 1e4)
     - 0.0075
     - 0.0013
     - 0.782
     - 0.074
     - 1.0
     - 0.1
   * - 70 kg, 1.70 m (default)
     - 9
     - LBC best (lambda 10000)
     - 0.0075
     - 0.0013
     - 0.782
     - 0.074
     - 1.0
     - 0.1
   * - 70 kg, 1.70 m (default)
     - 16 (max-size)
     - LBC (lambda 1e4)
     - 0.0070
     - 0.0014
     - 0.105
     - 0.027
     - 3.2
     - 0.2
   * - 70 kg, 1.70 m (default)
     - 16 (max-size)
     - LBC best (lambda 100000)
     - 0.0075
     - 0.0013
     - 0.067
     - 0.019
     - 3.2
     - 0.2
   * - 55 kg, 1.60 m
     - 2
     - LBC (lambda 1e4)
     - 0.0392
     - 0.0243
     - 2.773
     - 1.694
     - 0.5
     - 0.0
   * - 55 kg, 1.60 m
     - 2
     - LBC best (lambda inf)
     - 0.0408
     - 0.0235
     - 2.375
     - 1.531
     - 1.9
     - 0.1
   * - 55 kg, 1.60 m
     - 3
     - LBC (lambda 1e4)
     - 0.0191
     - 0.0065
     - 2.069
     - 0.586
     - 0.3
     - 0.0
   * - 55 kg, 1.60 m
     - 3
     - LBC best (lambda inf)
     - 0.0199
     - 0.0063
     - 1.951
     - 0.563
     - 0.3
     - 0.0
   * - 55 kg, 1.60 m
     - 5
     - LBC (lambda 1e4)
     - 0.0134
     - 0.0029
     - 1.851
     - 0.266
     - 1.1
     - 0.1
   * - 55 kg, 1.60 m
     - 5
     - LBC best (lambda inf)
     - 0.0123
     - 0.0028
     - 1.777
     - 0.265
     - 1.1
     - 0.1
   * - 55 kg, 1.60 m
     - 9
     - LBC (lambda 1e4)
     - 0.0108
     - 0.0013
     - 1.105
     - 0.096
     - 1.2
     - 0.1
   * - 55 kg, 1.60 m
     - 9
     - LBC best (lambda inf)
     - 0.0108
     - 0.0013
     - 1.094
     - 0.095
     - 1.3
     - 0.1
   * - 55 kg, 1.60 m
     - 14 (met)
     - LBC (lambda 1e4)
     - 0.0031
     - 0.0007
     - 0.039
     - 0.017
     - 1.1
     - 0.1
   * - 55 kg, 1.60 m
     - 14 (met)
     - LBC best (lambda inf)
     - 0.0031
     - 0.0006
     - 0.039
     - 0.016
     - 1.0
     - 0.1
   * - 95 kg, 1.85 m
     - 2
     - LBC (lambda 1e4)
     - 0.0921
     - 0.0610
     - 1.292
     - 0.732
     - 1.6
     - 0.1
   * - 95 kg, 1.85 m
     - 2
     - LBC best (lambda inf)
     - 0.0952
     - 0.0612
     - 1.257
     - 0.670
     - 0.8
     - 0.1
   * - 95 kg, 1.85 m
     - 3
     - LBC (lambda 1e4)
     - 0.0324
     - 0.0179
     - 1.363
     - 0.287
     - 1.7
     - 0.1
   * - 95 kg, 1.85 m
     - 3
     - LBC best (lambda inf)
     - 0.0354
     - 0.0181
     - 1.299
     - 0.298
     - 3.7
     - 0.2
   * - 95 kg, 1.85 m
     - 5
     - LBC (lambda 1e4)
     - 0.0181
     - 0.0053
     - 1.281
     - 0.208
     - 3.6
     - 0.2
   * - 95 kg, 1.85 m
     - 5
     - LBC best (lambda inf)
     - 0.0183
     - 0.0053
     - 1.272
     - 0.208
     - 4.4
     - 0.2
   * - 95 kg, 1.85 m
     - 9
     - LBC (lambda 1e4)
     - 0.0122
     - 0.0026
     - 0.966
     - 0.101
     - 3.5
     - 0.2
   * - 95 kg, 1.85 m
     - 9
     - LBC best (lambda inf)
     - 0.0124
     - 0.0026
     - 0.929
     - 0.102
     - 3.9
     - 0.2
   * - 95 kg, 1.85 m
     - 16 (max-size)
     - LBC (lambda 1e4)
     - 0.0108
     - 0.0052
     - 0.278
     - 0.074
     - 20.6
     - 0.8
   * - 95 kg, 1.85 m
     - 16 (max-size)
     - LBC best (lambda inf)
     - 0.0109
     - 0.0051
     - 0.275
     - 0.073
     - 20.6
     - 0.8
   * - 120 kg, 1.95 m
     - 2
     - LBC (lambda 1e4)
     - 0.0899
     - 0.0597
     - 3.985
     - 1.514
     - 112.0
     - 4.8
   * - 120 kg, 1.95 m
     - 2
     - LBC best (lambda inf)
     - 0.1030
     - 0.0639
     - 3.851
     - 1.542
     - 112.0
     - 4.8
   * - 120 kg, 1.95 m
     - 3
     - LBC (lambda 1e4)
     - 0.0831
     - 0.0263
     - 3.776
     - 0.932
     - 112.0
     - 4.8
   * - 120 kg, 1.95 m
     - 3
     - LBC best (lambda inf)
     - 0.0445
     - 0.0183
     - 3.673
     - 1.042
     - 112.0
     - 4.8
   * - 120 kg, 1.95 m
     - 5
     - LBC (lambda 1e4)
     - 0.0502
     - 0.0087
     - 3.628
     - 0.571
     - 112.0
     - 4.9
   * - 120 kg, 1.95 m
     - 5
     - LBC best (lambda inf)
     - 0.0519
     - 0.0087
     - 3.533
     - 0.583
     - 112.0
     - 4.9
   * - 120 kg, 1.95 m
     - 9
     - LBC (lambda 1e4)
     - 0.0133
     - 0.0031
     - 3.437
     - 0.329
     - 112.0
     - 5.1
   * - 120 kg, 1.95 m
     - 9
     - LBC best (lambda inf)
     - 0.0134
     - 0.0031
     - 3.375
     - 0.327
     - 112.0
     - 5.1
   * - 120 kg, 1.95 m
     - 16 (max-size)
     - LBC (lambda 1e4)
     - 0.0133
     - 0.0064
     - 0.303
     - 0.071
     - 106.6
     - 5.0
   * - 120 kg, 1.95 m
     - 16 (max-size)
     - LBC best (lambda 1000)
     - 0.0130
     - 0.0065
     - 0.303
     - 0.088
     - 106.6
     - 5.0

.. list-table:: LBC vs trajectory blending (same goals)
   :header-rows: 1

   * - subject
     - policies
     - blend
     - worst angle (rad)
     - mean angle (rad)
     - worst velocity (rad/s)
     - mean velocity (rad/s)
     - worst miss (mm)
     - mean miss (mm)
   * - 70 kg, 1.70 m (default)
     - 2
     - LBC (lambda 1e4)
     - 0.0756
     - 0.0502
     - 3.486
     - 1.998
     - 0.9
     - 0.1
   * - 70 kg, 1.70 m (default)
     - 2
     - phase-aligned
     - 0.0142
     - 0.0087
     - 2.332
     - 1.316
     - 0.4
     - 0.0
   * - 70 kg, 1.70 m (default)
     - 2
     - clock-time nominal
     - 0.0324
     - 0.0189
     - 2.255
     - 1.277
     - 0.1
     - 0.0
   * - 70 kg, 1.70 m (default)
     - 3
     - LBC (lambda 1e4)
     - 0.0432
     - 0.0178
     - 2.312
     - 0.641
     - 0.8
     - 0.1
   * - 70 kg, 1.70 m (default)
     - 3
     - phase-aligned
     - 0.0062
     - 0.0032
     - 2.119
     - 0.620
     - 0.0
     - 0.0
   * - 70 kg, 1.70 m (default)
     - 3
     - clock-time nominal
     - 0.0122
     - 0.0045
     - 2.078
     - 0.603
     - 0.1
     - 0.0
   * - 70 kg, 1.70 m (default)
     - 5
     - LBC (lambda 1e4)
     - 0.0091
     - 0.0025
     - 1.777
     - 0.267
     - 0.9
     - 0.1
   * - 70 kg, 1.70 m (default)
     - 5
     - phase-aligned
     - 0.0056
     - 0.0015
     - 1.830
     - 0.284
     - 0.9
     - 0.0
   * - 70 kg, 1.70 m (default)
     - 5
     - clock-time nominal
     - 0.0065
     - 0.0013
     - 1.796
     - 0.277
     - 0.9
     - 0.0
   * - 70 kg, 1.70 m (default)
     - 9
     - LBC (lambda 1e4)
     - 0.0075
     - 0.0013
     - 0.782
     - 0.074
     - 1.0
     - 0.1
   * - 70 kg, 1.70 m (default)
     - 9
     - phase-aligned
     - 0.0040
     - 0.0005
     - 1.344
     - 0.113
     - 1.0
     - 0.1
   * - 70 kg, 1.70 m (default)
     - 9
     - clock-time nominal
     - 0.0017
     - 0.0003
     - 1.306
     - 0.110
     - 1.0
     - 0.1
   * - 70 kg, 1.70 m (default)
     - 16 (max-size)
     - LBC (lambda 1e4)
     - 0.0070
     - 0.0014
     - 0.105
     - 0.027
     - 3.2
     - 0.2
   * - 70 kg, 1.70 m (default)
     - 16 (max-size)
     - phase-aligned
     - 0.0027
     - 0.0012
     - 0.072
     - 0.028
     - 3.2
     - 0.1
   * - 70 kg, 1.70 m (default)
     - 16 (max-size)
     - clock-time nominal
     - 0.0012
     - 0.0006
     - 0.072
     - 0.035
     - 3.2
     - 0.1
   * - 55 kg, 1.60 m
     - 2
     - LBC (lambda 1e4)
     - 0.0392
     - 0.0243
     - 2.773
     - 1.694
     - 0.5
     - 0.0
   * - 55 kg, 1.60 m
     - 2
     - phase-aligned
     - 0.0171
     - 0.0115
     - 1.952
     - 1.075
     - 0.3
     - 0.0
   * - 55 kg, 1.60 m
     - 2
     - clock-time nominal
     - 0.0136
     - 0.0091
     - 2.017
     - 1.196
     - 0.1
     - 0.0
   * - 55 kg, 1.60 m
     - 3
     - LBC (lambda 1e4)
     - 0.0191
     - 0.0065
     - 2.069
     - 0.586
     - 0.3
     - 0.0
   * - 55 kg, 1.60 m
     - 3
     - phase-aligned
     - 0.0069
     - 0.0035
     - 1.821
     - 0.508
     - 0.0
     - 0.0
   * - 55 kg, 1.60 m
     - 3
     - clock-time nominal
     - 0.0069
     - 0.0028
     - 1.853
     - 0.541
     - 0.1
     - 0.0
   * - 55 kg, 1.60 m
     - 5
     - LBC (lambda 1e4)
     - 0.0134
     - 0.0029
     - 1.851
     - 0.266
     - 1.1
     - 0.1
   * - 55 kg, 1.60 m
     - 5
     - phase-aligned
     - 0.0025
     - 0.0009
     - 1.601
     - 0.233
     - 1.1
     - 0.0
   * - 55 kg, 1.60 m
     - 5
     - clock-time nominal
     - 0.0040
     - 0.0009
     - 1.621
     - 0.240
     - 1.1
     - 0.0
   * - 55 kg, 1.60 m
     - 9
     - LBC (lambda 1e4)
     - 0.0108
     - 0.0013
     - 1.105
     - 0.096
     - 1.2
     - 0.1
   * - 55 kg, 1.60 m
     - 9
     - phase-aligned
     - 0.0009
     - 0.0002
     - 1.177
     - 0.095
     - 1.3
     - 0.1
   * - 55 kg, 1.60 m
     - 9
     - clock-time nominal
     - 0.0011
     - 0.0002
     - 1.186
     - 0.096
     - 1.3
     - 0.1
   * - 55 kg, 1.60 m
     - 14 (met)
     - LBC (lambda 1e4)
     - 0.0031
     - 0.0007
     - 0.039
     - 0.017
     - 1.1
     - 0.1
   * - 55 kg, 1.60 m
     - 14 (met)
     - phase-aligned
     - 0.0032
     - 0.0014
     - 0.050
     - 0.025
     - 0.1
     - 0.0
   * - 55 kg, 1.60 m
     - 14 (met)
     - clock-time nominal
     - 0.0008
     - 0.0003
     - 0.041
     - 0.014
     - 1.1
     - 0.0
   * - 95 kg, 1.85 m
     - 2
     - LBC (lambda 1e4)
     - 0.0921
     - 0.0610
     - 1.292
     - 0.732
     - 1.6
     - 0.1
   * - 95 kg, 1.85 m
     - 2
     - phase-aligned
     - 0.0362
     - 0.0180
     - 2.758
     - 1.396
     - 4.9
     - 0.1
   * - 95 kg, 1.85 m
     - 2
     - clock-time nominal
     - 0.0609
     - 0.0318
     - 2.817
     - 1.546
     - 4.9
     - 0.1
   * - 95 kg, 1.85 m
     - 3
     - LBC (lambda 1e4)
     - 0.0324
     - 0.0179
     - 1.363
     - 0.287
     - 1.7
     - 0.1
   * - 95 kg, 1.85 m
     - 3
     - phase-aligned
     - 0.0122
     - 0.0057
     - 2.873
     - 0.855
     - 4.9
     - 0.1
   * - 95 kg, 1.85 m
     - 3
     - clock-time nominal
     - 0.0270
     - 0.0091
     - 2.773
     - 0.793
     - 4.9
     - 0.2
   * - 95 kg, 1.85 m
     - 5
     - LBC (lambda 1e4)
     - 0.0181
     - 0.0053
     - 1.281
     - 0.208
     - 3.6
     - 0.2
   * - 95 kg, 1.85 m
     - 5
     - phase-aligned
     - 0.0086
     - 0.0021
     - 2.675
     - 0.438
     - 4.9
     - 0.2
   * - 95 kg, 1.85 m
     - 5
     - clock-time nominal
     - 0.0073
     - 0.0018
     - 2.583
     - 0.414
     - 4.9
     - 0.2
   * - 95 kg, 1.85 m
     - 9
     - LBC (lambda 1e4)
     - 0.0122
     - 0.0026
     - 0.966
     - 0.101
     - 3.5
     - 0.2
   * - 95 kg, 1.85 m
     - 9
     - phase-aligned
     - 0.0060
     - 0.0007
     - 2.078
     - 0.201
     - 4.0
     - 0.2
   * - 95 kg, 1.85 m
     - 9
     - clock-time nominal
     - 0.0077
     - 0.0009
     - 1.949
     - 0.190
     - 4.0
     - 0.2
   * - 95 kg, 1.85 m
     - 16 (max-size)
     - LBC (lambda 1e4)
     - 0.0108
     - 0.0052
     - 0.278
     - 0.074
     - 20.6
     - 0.8
   * - 95 kg, 1.85 m
     - 16 (max-size)
     - phase-aligned
     - 0.0044
     - 0.0019
     - 0.230
     - 0.037
     - 20.6
     - 0.7
   * - 95 kg, 1.85 m
     - 16 (max-size)
     - clock-time nominal
     - 0.0034
     - 0.0010
     - 0.230
     - 0.046
     - 20.6
     - 0.7
   * - 120 kg, 1.95 m
     - 2
     - LBC (lambda 1e4)
     - 0.0899
     - 0.0597
     - 3.985
     - 1.514
     - 112.0
     - 4.8
   * - 120 kg, 1.95 m
     - 2
     - phase-aligned
     - 0.0734
     - 0.0365
     - 3.735
     - 1.905
     - 112.0
     - 4.8
   * - 120 kg, 1.95 m
     - 2
     - clock-time nominal
     - 0.1054
     - 0.0575
     - 3.811
     - 2.070
     - 112.0
     - 4.8
   * - 120 kg, 1.95 m
     - 3
     - LBC (lambda 1e4)
     - 0.0831
     - 0.0263
     - 3.776
     - 0.932
     - 112.0
     - 4.8
   * - 120 kg, 1.95 m
     - 3
     - phase-aligned
     - 0.0678
     - 0.0220
     - 3.778
     - 1.146
     - 112.0
     - 4.8
   * - 120 kg, 1.95 m
     - 3
     - clock-time nominal
     - 0.0668
     - 0.0194
     - 3.791
     - 1.100
     - 112.0
     - 4.8
   * - 120 kg, 1.95 m
     - 5
     - LBC (lambda 1e4)
     - 0.0502
     - 0.0087
     - 3.628
     - 0.571
     - 112.0
     - 4.9
   * - 120 kg, 1.95 m
     - 5
     - phase-aligned
     - 0.0407
     - 0.0068
     - 3.771
     - 0.681
     - 112.0
     - 4.9
   * - 120 kg, 1.95 m
     - 5
     - clock-time nominal
     - 0.0266
     - 0.0050
     - 3.730
     - 0.630
     - 112.0
     - 4.8
   * - 120 kg, 1.95 m
     - 9
     - LBC (lambda 1e4)
     - 0.0133
     - 0.0031
     - 3.437
     - 0.329
     - 112.0
     - 5.1
   * - 120 kg, 1.95 m
     - 9
     - phase-aligned
     - 0.0208
     - 0.0017
     - 3.686
     - 0.353
     - 112.0
     - 4.9
   * - 120 kg, 1.95 m
     - 9
     - clock-time nominal
     - 0.0153
     - 0.0016
     - 3.544
     - 0.335
     - 112.0
     - 4.9
   * - 120 kg, 1.95 m
     - 16 (max-size)
     - LBC (lambda 1e4)
     - 0.0133
     - 0.0064
     - 0.303
     - 0.071
     - 106.6
     - 5.0
   * - 120 kg, 1.95 m
     - 16 (max-size)
     - phase-aligned
     - 0.0056
     - 0.0022
     - 0.303
     - 0.061
     - 106.6
     - 4.9
   * - 120 kg, 1.95 m
     - 16 (max-size)
     - clock-time nominal
     - 0.0046
     - 0.0013
     - 0.303
     - 0.063
     - 106.6
     - 4.9
