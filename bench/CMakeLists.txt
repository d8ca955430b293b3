# The core benchmark joins here (bench/core_bench.cpp).
