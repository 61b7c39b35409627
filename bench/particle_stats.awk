# Summary numbers of a particle state in Grist's final_particles.csv layout
# (columns found by name): count, mean and max centre height, and the
# translational kinetic energy sum(m v^2 / 2) with m = density * 4/3 pi r^3.
# The benchmarks print these for every run so a reader can see that two codes,
# or two thread counts, simulated the same physics.
#
#   awk -v density=2500 -f particle_stats.awk final_particles.csv
#   -> particles=24757 mean_z=0.0305858 max_z=0.0617577 ke_translational=3.037e-07
BEGIN { FS = ","; pi = 3.14159265358979323846; if (density == "") density = 2500 }
NR == 1 { for (c = 1; c <= NF; c++) col[$c] = c; next }
NF > 0 {
    n++
    z = $col["z"] + 0
    sum_z += z
    if (n == 1 || z > max_z) max_z = z
    r = $col["radius"] + 0
    v2 = $col["vx"] * $col["vx"] + $col["vy"] * $col["vy"] + $col["vz"] * $col["vz"]
    ke += 0.5 * density * (4.0 / 3.0) * pi * r * r * r * v2
}
END {
    if (n == 0) { print "particles=0"; exit 1 }
    printf "particles=%d mean_z=%.6g max_z=%.6g ke_translational=%.4g\n", n, sum_z / n, max_z, ke
}
