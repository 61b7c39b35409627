# Benchmarks are scripts around the grist command (bench/dense_bed,
# bench/vs_liggghts); nothing to build here yet.
