# scripts/results/departures.gp — the two departures from seed 000 on stiff supports
# (scripts/results/pages.py): K - K(0) and phi* - phi0 against phi0, one row of panels a beta.
# Fixed text, run in the page directory: ARG1 the picture, ARG2 its format (png, pdf, svg),
# ARG3 scripts/gp/style.gp, ARG4 the grid's CSV (beta,phi0_deg,...,phi_star_minus_phi0_deg,
# K_minus_K0), ARG5 the betas (numbers, space separated), ARG6 the re-solves' CSV
# (beta,phi0_deg,solver,tol,K,phi_star_minus_phi0_deg,error_estimate,K_minus_K0), ARG7 the
# vertical range of each beta's phi* - phi0 panel, two words a beta ('auto auto' or two numbers).
# All strings, never read as code.
out = ARG1
plot_format = ARG2
data = ARG4
betas = ARG5
conf = ARG6
zoom = ARG7
nb = words(betas)
plot_w = 1400
plot_h = 420 * nb + 60
load ARG3  # (load clears ARG1..ARG9: copied above)
set output out
set datafile separator ','
set datafile missing 'NaN'
sel(b, v) = (abs($1 - b) <= 1e-9 * b ? v : NaN)
seli(b, v) = (abs($1 - b) <= 1e-9 * b && strcol(3) eq 'integral' ? v : NaN)
set multiplot layout nb,2 title 'departures from seed 000 on stiff supports: moc --tol 10^{-6} (lines), integral re-solves (open circles)' font ',13'
set xrange [0:90]
set xtics 15
set xlabel 'impact angle φ_0 from the normal [°]'
set key below horizontal
do for [i=1:nb] {
  b = word(betas, i) + 0
  set title sprintf('β = %g: K first falls with φ_0, then rises', b)
  set autoscale y
  set ylabel 'K(φ_0) − K(0°) (dimensionless)'
  plot data skip 1 using 2:(sel(b, $9)) with linespoints lt i pt 7 ps 0.45 title sprintf('moc, β = %g', b), \
       conf skip 1 using 2:(seli(b, $8)) with points lt 7 pt 6 ps 2 title 'integral', \
       0 with lines dt 2 lc rgb '#666666' notitle
  set title sprintf('β = %g: φ^* − φ_0 (below 0: φ^* < φ_0), zoomed on the dip', b)
  if (word(zoom, 2 * i - 1) eq 'auto') { set autoscale y } else { set yrange [word(zoom, 2 * i - 1) + 0 : word(zoom, 2 * i) + 0] }
  set ylabel 'φ^* − φ_0 [°]'
  plot data skip 1 using 2:(sel(b, $8)) with linespoints lt i pt 7 ps 0.45 title sprintf('moc, β = %g', b), \
       conf skip 1 using 2:(seli(b, $6)) with points lt 7 pt 6 ps 2 title 'integral', \
       0 with lines dt 2 lc rgb '#666666' notitle
}
unset multiplot
set output
