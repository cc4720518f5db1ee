# Benchmarks: programs that print a table and, last, one JSON line. Never run by ctest.
