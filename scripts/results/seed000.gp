# scripts/results/seed000.gp — seed 000's Figs. 1-2 recomputed (scripts/results/pages.py): K and
# phi* against phi0, one curve a beta. Fixed text, run in the page directory:
# ARG1 the picture (its name), ARG2 its format (png, pdf, svg), ARG3 scripts/gp/style.gp,
# ARG4 the CSV (beta,phi0_deg,tau_star,K,phi_star_deg,z_star,...; NaN where no result),
# ARG5 the betas, space separated (numbers). All strings, never read as code.
out = ARG1
plot_format = ARG2
data = ARG4
betas = ARG5
plot_w = 1400
plot_h = 620
load ARG3  # (load clears ARG1..ARG9: copied above)
set output out
set datafile separator ','
set datafile missing 'NaN'
nb = words(betas)
sel(b, v) = (abs($1 - b) <= 1e-9 * b ? v : NaN)
set multiplot layout 1,2 title 'seed 000, Figs. 1–2: moc --tol 10^{-6}, V_0 = a (dimensionless β = hm/(2ρa))' font ',13'
set xrange [0:90]
set xtics 15
set xlabel 'impact angle φ_0 from the normal [°]'
set key bottom right
set title 'energy coefficient of restitution'
set ylabel 'K = (l′^2 + u_0′^2)/V_0^2 (dimensionless)'
set yrange [0:1.02]
plot for [i=1:nb] data skip 1 using 2:(sel(word(betas, i) + 0, $4)) with linespoints lt i pt 7 ps 0.45 \
       title sprintf('β = %g', word(betas, i) + 0)
set title 'reflection angle'
set ylabel 'φ^* [°]'
set yrange [0:92]
set key bottom right
plot for [i=1:nb] data skip 1 using 2:(sel(word(betas, i) + 0, $5)) with linespoints lt i pt 7 ps 0.45 \
       title sprintf('β = %g', word(betas, i) + 0), \
     x with lines dt 2 lw 1.5 lc rgb '#666666' title 'φ^* = φ_0'
unset multiplot
set output
