#!/usr/bin/env bash
# Workspace maps and volumes of one shipped robot (docs/MODEL.md §Workspace metrics) into
# results/robots/<name>/workspace/: two position slices through the home pose (z = 0 over x-y,
# y = 0 over x-z, 41 x 41 points over 0.95 of the frame) with every metric, their figures, and
# the grid and ray volumes, all at R = I. Disturbance box, so that suspended robots compare
# with the others: 10 % of the platform's weight on each force axis, and that force at a 0.1 m
# lever arm on each moment axis (at the platform's half size ACROBOT's home is infeasible).
# Usage: scripts/robot_workspace.sh NAME RESOLUTION_M   (run from the repository root, built)
set -euo pipefail
NAME="$1"
RES="$2"
ROBOT="studies/robots/$NAME.json"
OUT="results/robots/$NAME/workspace"
PY=/usr/bin/python3
CDPR=build/studies/cdpr
mkdir -p "$OUT"
# The rays' boundary points (10242 rows) are not kept.
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
# The frame's half extents from the robot file.
read -r HX HY HZ F M < <("$PY" -c "import json,sys; d=json.load(open(sys.argv[1])); \
f=d['frame']; p=d['platform']; F=0.1*p['mass_kg']*9.81; \
print(*['%.6g' % (0.95 * f[k]) for k in ('half_length_m', 'half_width_m', 'half_height_m')], \
'%.6g' % F, '%.6g' % (0.1*F))" "$ROBOT")
XY=("$CDPR" workspace "$ROBOT" --force "$F" --moment "$M" --metrics --lo "-$HX,-$HY,0" --hi "$HX,$HY,0" --n 41,41,1
    --out "$OUT/slice_xy_z0.csv")
XZ=("$CDPR" workspace "$ROBOT" --force "$F" --moment "$M" --metrics --lo "-$HX,0,-$HZ" --hi "$HX,0,$HZ" --n 41,1,41
    --out "$OUT/slice_xz_y0.csv")
CONE=("$CDPR" workspace "$ROBOT" --force "$F" --moment "$M" --mode total-orientation
      --cone-angle 0.1 --lo "-$HX,-$HY,0" --hi "$HX,$HY,0" --n 41,41,1
      --out "$OUT/slice_xy_z0_cone_0.1rad.csv")
VOL=("$CDPR" workspace "$ROBOT" --force "$F" --moment "$M" --mode volume --resolution "$RES" --ray-level 5 --out "$TMP/rays.csv")
VOLI=("$CDPR" workspace "$ROBOT" --force "$F" --moment "$M" --mode volume --resolution "$RES" --ray-level 5 --interference-free
      --out "$TMP/rays_interference_free.csv")
"${XY[@]}" >/dev/null
"${XZ[@]}" >/dev/null
"$PY" plots/workspace_maps.py "$OUT/slice_xy_z0.csv" "$OUT/slice_xz_y0.csv" --title "$NAME" \
  >/dev/null
C1="$("${CONE[@]}")"
V1="$("${VOL[@]}")"
V2="$("${VOLI[@]}" 2>&1)" || true  # e.g. interference at the start
# The timings vary from run to run; the volumes do not.
{
  echo "# Workspace of $NAME"
  echo
  echo "Written by \`scripts/robot_workspace.sh $NAME $RES\` (docs/MODEL.md §Workspace metrics):"
  echo "positions at R = I, gravity plus the disturbance box $F N / $M N m (10 % of the weight,"
  echo "and that force at a 0.1 m lever arm), tensions within each"
  echo "cable's limits, lengths within their limits; the box is the frame. The timings are those"
  echo "of the run that wrote this file (2 cores shared with other jobs); the rays' boundary"
  echo "points (--out) are not kept."
  echo
  echo "## Volumes"
  echo
  echo "Wrench-feasible positions:"
  echo
  echo '```'
  echo "${VOL[*]//$TMP\//}"
  echo "${V1//$TMP\//}"
  echo '```'
  echo
  echo "The same without interference (cable-cable or cable-platform):"
  echo
  echo '```'
  echo "${VOLI[*]//$TMP\//}"
  echo "${V2//$TMP\//}"
  echo '```'
  echo
  echo "## Total orientation"
  echo
  echo "The x-y slice again, a position feasible only if every rotation up to 0.1 rad (5.7 deg)"
  echo "about any axis is (85 rotations; \`margin_N\` is then the smallest capacity margin):"
  echo
  echo '```'
  echo "${CONE[*]}"
  echo "$C1"
  echo '```'
  echo
  echo "## Maps"
  echo
  echo "\`${XY[*]}\`"
  echo
  echo "\`${XZ[*]}\`"
  echo
  echo "\`$PY plots/workspace_maps.py $OUT/slice_xy_z0.csv $OUT/slice_xz_y0.csv --title $NAME\`"
  echo
  echo "![x-y slice](map_slice_xy_z0.png) ![x-z slice](map_slice_xz_y0.png)"
  echo
  echo "Capacity margin (N) of the feasible positions, moments counted at the platform's half"
  echo "size; grey: infeasible; dotted: interference (FIGURES.md has the captions)."
  echo
  echo "| slice | poses | feasible | with interference | cable-cable | cable-platform |"
  echo "| --- | --- | --- | --- | --- | --- |"
  for s in slice_xy_z0 slice_xz_y0; do
    # Columns: 9 feasible, 12 interference, 13 cable_cable, 14 cable_platform.
    awk -F, -v s="$s" 'NR > 1 { n++; f += $9; i += $12; c += ($13 > 0); p += ($14 > 0) }
      END { printf "| %s | %d | %d | %d | %d | %d |\n", s, n, f, i, c, p }' "$OUT/$s.csv"
  done
  # With the platform as the hull of its anchors no anchor is inside it; should every pose
  # still have a cable-platform crossing, the geometry is suspect: say so.
  if awk -F, 'NR > 1 && $14 == 0 { found = 1 } END { exit found }' "$OUT/slice_xy_z0.csv" \
     "$OUT/slice_xz_y0.csv"; then
    echo
    echo "Every pose has cable-platform interference (docs/MODEL.md §Interference): check the"
    echo "platform anchors of the robot file."
  fi
} >"$OUT/SUMMARY.md"
echo "$OUT/SUMMARY.md"
