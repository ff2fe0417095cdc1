# Benchmarks print their figures beside a baseline in one run; see bench/README.md.
