# Converts a LIGGGHTS custom dump (one snapshot, written by
# "write_dump all custom FILE id type radius x y z vx vy vz") into the column
# layout of Grist's final_particles.csv, so both codes' final states can be
# compared by the same tools (bench/particle_stats.awk).
#
#   awk -v material=beads -f liggghts_dump_to_csv.awk final.dump > final_particles.csv
BEGIN { if (material == "") material = "beads" }
/^ITEM: ATOMS/ {
    for (c = 3; c <= NF; c++) col[$c] = c - 2
    split("x y z radius vx vy vz", need, " ")
    for (k in need) if (!(need[k] in col)) {
        print "liggghts_dump_to_csv.awk: dump lacks column " need[k] > "/dev/stderr"
        exit 2
    }
    print "x,y,z,radius,material,vx,vy,vz"
    atoms = 1
    next
}
/^ITEM:/ { atoms = 0; next }
atoms && NF > 0 {
    printf "%s,%s,%s,%s,%s,%s,%s,%s\n", $col["x"], $col["y"], $col["z"], $col["radius"], material,
           $col["vx"], $col["vy"], $col["vz"]
}
