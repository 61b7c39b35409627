# Converts a Grist final_particles.csv (header x,y,z,radius,material,vx,vy,vz,
# columns found by name) into a LIGGGHTS read_data file for atom_style
# granular, so LIGGGHTS starts from exactly the packing Grist settled.
#
#   awk -v density=2500 -v lo=0 -v hi=0.1 -f csv_to_liggghts_data.awk final_particles.csv > packing.data
#
# Every particle becomes atom type 1 (type 2 is kept for the walls, which need
# their own material entry in LIGGGHTS). Atom lines are
# "atom-ID atom-type diameter density x y z"; the Velocities section
# "atom-ID vx vy vz wx wy wz" carries the linear velocities (Grist's CSV has no
# angular ones, and Grist also restarts with zero spin).
BEGIN {
    FS = ","
    if (density == "" || lo == "" || hi == "") {
        print "csv_to_liggghts_data.awk: pass -v density=... -v lo=... -v hi=..." > "/dev/stderr"
        exit 2
    }
}
NR == 1 {
    for (c = 1; c <= NF; c++) col[$c] = c
    split("x y z radius", need, " ")
    for (k in need) if (!(need[k] in col)) {
        print "csv_to_liggghts_data.awk: column " need[k] " missing from the header" > "/dev/stderr"
        exit 2
    }
    has_v = ("vx" in col) && ("vy" in col) && ("vz" in col)
    next
}
NF > 0 {
    n++
    x[n] = $col["x"]; y[n] = $col["y"]; z[n] = $col["z"]; d[n] = 2 * $col["radius"]
    if (has_v) { vx[n] = $col["vx"]; vy[n] = $col["vy"]; vz[n] = $col["vz"] }
    else       { vx[n] = 0; vy[n] = 0; vz[n] = 0 }
}
END {
    if (n == 0) {
        print "csv_to_liggghts_data.awk: no particles in the input" > "/dev/stderr"
        exit 2
    }
    print "LIGGGHTS data file converted from a Grist final_particles.csv"
    print ""
    printf "%d atoms\n2 atom types\n\n", n
    printf "%.16g %.16g xlo xhi\n%.16g %.16g ylo yhi\n%.16g %.16g zlo zhi\n\n", lo, hi, lo, hi, lo, hi
    print "Atoms"
    print ""
    for (i = 1; i <= n; i++) printf "%d 1 %.16g %.16g %s %s %s\n", i, d[i], density, x[i], y[i], z[i]
    print ""
    print "Velocities"
    print ""
    for (i = 1; i <= n; i++) printf "%d %s %s %s 0 0 0\n", i, vx[i], vy[i], vz[i]
}
