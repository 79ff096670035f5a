#!/usr/bin/env bash
# Runs the five particle-update variants of the two-disk impact and plots them:
# energy.png (kinetic, strain and total energy) and noise.png (stress and velocity of the
# particle at the left disk's centre). Outputs of the runs go to out/ here (not committed).
#
# Usage: examples/fmpm-vs-flip/run.sh   (from anywhere; FMPM_BIN=path skips the build)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cd "$root"

if [[ -z "${FMPM_BIN:-}" ]]; then
    cargo build --release -p fmpm-cli
    FMPM_BIN="$root/target/release/fmpm"
fi

methods=(flip pic fmpm2 fmpm4 fmpm8)
labels=(FLIP "PIC = FMPM(1)" "FMPM(2)" "FMPM(4)" "FMPM(8)")

globals=()
label_args=()
for i in "${!methods[@]}"; do
    m="${methods[$i]}"
    TIMEFORMAT="$(printf '%-6s' "$m") %R s"
    time "$FMPM_BIN" run --quiet "$here/$m.xml"
    globals+=("$here/out/$m.global")
    label_args+=(--label "${labels[$i]}")
done

# Energy lost by the end: 1 - (KE + SE)(end) / (KE + SE)(first row).
echo "energy lost by t = end (kinetic + strain):"
for i in "${!methods[@]}"; do
    awk -v name="${labels[$i]}" '
        /^#/ { next }
        NF { e = $2 + $3; if (!started) { e0 = e; started = 1 } }
        END { printf "  %-14s %6.2f %%\n", name, 100 * (1 - e / e0) }' "${globals[$i]}"
done

# Noise at the probe particle after the impact (t >= 3 ms): RMS of the difference between its
# velocity and an 11-row (0.22 ms) moving average of it.
col=$(sed -n 's/^#setName\t//p' "${globals[0]}" | tr '\t' '\n' | grep -n '^"velx pt ' | cut -d: -f1)
echo "velx noise at the probe particle, t >= 3 ms (RMS about an 11-row moving average):"
for i in "${!methods[@]}"; do
    awk -v name="${labels[$i]}" -v c=$((col + 1)) '
        /^#/ || !NF { next }
        $1 >= 3 { v[n++] = $c }
        END {
            for (i = 5; i < n - 5; i++) {
                m = 0; for (j = i - 5; j <= i + 5; j++) m += v[j]
                d = v[i] - m / 11; s += d * d; k++
            }
            printf "  %-14s %7.1f mm/s\n", name, sqrt(s / k)
        }' "${globals[$i]}"
done

"$FMPM_BIN" plot "${globals[@]}" "${label_args[@]}" \
    --column "Kinetic Energy" --column "Strain Energy" \
    --column "Kinetic Energy+Strain Energy" \
    --y-label "kinetic energy (J)" --y-label "strain energy (J)" --y-label "total energy (J)" \
    --title "Two-disk impact: energy by particle update (CFL 0.2, 1 mm cells)" \
    --x-label "time (ms)" --width 1200 --height 1000 -o "$here/energy.png"

# The probe particle's columns are named after its number, e.g. "sxx pt 1354".
names=$(sed -n 's/^#setName\t//p' "${globals[0]}" | tr '\t' '\n' | tr -d '"')
sxx=$(grep '^sxx pt ' <<<"$names")
velx=$(grep '^velx pt ' <<<"$names")
"$FMPM_BIN" plot "${globals[@]}" "${label_args[@]}" \
    --column "$sxx" --column "$velx" \
    --y-label "sxx at the centre of the left disk (MPa)" \
    --y-label "velx at the centre of the left disk (mm/s)" \
    --title "Two-disk impact: one particle's stress and velocity" \
    --x-label "time (ms)" --width 1200 --height 900 -o "$here/noise.png"

echo "wrote $here/energy.png and $here/noise.png"
