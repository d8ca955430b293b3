"""ppj_bench: the benchmarks of ppj (`ppj bench`)."""
