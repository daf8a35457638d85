# scripts/gp/compliant.gp — the compliant head's force histories (scripts/figure-compliant.py).
# Fixed text; run in the directory of its data. ARG1: the picture (.png, .pdf or .svg: the
# format); ARG2: the CSV; ARG3: "K" (blocks of t,F: the rigid contact, then one a stiffness) or
# "piano" (t in ms, F in N); ARG4: the K plot's curve labels, separated by '|'.
plot_w = 1100
plot_h = 700
gp_dir = ''
gp_rest = ARG0
while (strstrt(gp_rest, '/') > 0) { gp_dir = gp_dir.gp_rest[1:strstrt(gp_rest, '/')]; gp_rest = gp_rest[strstrt(gp_rest, '/') + 1:] }
plot_format = 'png'
if (strlen(ARG1) > 4 && ARG1[strlen(ARG1) - 3:strlen(ARG1)] eq '.pdf') { plot_format = 'pdf' }
if (strlen(ARG1) > 4 && ARG1[strlen(ARG1) - 3:strlen(ARG1)] eq '.svg') { plot_format = 'svg' }
kind = ARG3
labels = ARG4
data = ARG2
load gp_dir.'style.gp'
set output ARG1
set datafile separator ','
set grid
if (kind eq 'K') {
  set title "Central impact, β = 1, V0 = a: a Hertzian head (p = 1.5) over four decades of K and the rigid contact\n(canonical units: ρ = T = 1, m = 2; integral solver for the heads at --tol 1e-6, analytic for the rigid)" font ',10'
  set xlabel 't / μ'
  set ylabel 'contact force F / (ρ a V0)'
  set xrange [0:4.7]
  n = 0
  rest = labels
  array L[8]
  while (strlen(rest) > 0 && n < 8) {
    n = n + 1
    i = strstrt(rest, '|')
    if (i > 0) { L[n] = rest[1:i - 1]; rest = rest[i + 1:] } else { L[n] = rest; rest = '' }
  }
  plot for [k = 1:n] data index (k - 1) using 1:2 with lines lw (k == 1 ? 4.0 : 1.6) title L[k] noenhanced
} else {
  set title "Piano-like case: C4-like string (L = 0.62 m, T = 670 N), head at 0.12 L, m = 2.97 g,\nK = 4.5e9, p = 2.5, V = 3 m/s; no string stiffness or losses (analytic: the delay ODE with the ends' images)" font ',10'
  set xlabel 't (ms)'
  set ylabel 'contact force F (N)'
  plot data using 1:2 with lines lw 2 title 'F(t)'
}
