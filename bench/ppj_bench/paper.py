"""The seed paper's own figures, for reference lines in the plots.

Ko, Jung, Lee, "GPU-Based Parallel Progressive Jittered Sampling" (Sungkyunkwan University),
Table 1: time to generate n samples of PJ on an Intel Core i7-5960X (the published CPU loop) and
of the proposed parallel method on an NVIDIA GeForce GTX 980Ti, in milliseconds.
"""

SOURCE = "Ko, Jung, Lee, GPU-Based Parallel Progressive Jittered Sampling, Table 1"
CPU_LABEL = "seed paper: PJ on CPU (i7-5960X)"
GPU_LABEL = "seed paper: parallel PJ on GPU (GTX 980Ti)"

# (samples, PJ on the CPU ms, the proposed GPU method ms). The paper's row labels 16K, 65.5K,
# 262K, 1M and 4.19M stand for 4^7 .. 4^11.
TABLE1 = [
    (16, 0.003, 0.54),
    (64, 0.007, 1.036),
    (256, 0.021, 1.537),
    (1024, 0.076, 2.035),
    (4096, 0.283, 2.536),
    (16384, 1.158, 3.03),
    (65536, 4.309, 3.534),
    (262144, 10.048, 4.039),
    (1048576, 31.922, 4.533),
    (4194304, 148.718, 5.025),
]
