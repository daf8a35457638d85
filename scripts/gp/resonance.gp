# scripts/gp/resonance.gp — the critical-speed resonance curve (scripts/figure-resonance.py).
# Fixed text; run in the directory of its data. ARG1: the picture (.png, .pdf or .svg: the
# format); ARG2: the CSV (blocks of v/a, |max deflection|/static, steady/static); ARG3: the
# curves' labels, separated by '|'.
plot_w = 1100
plot_h = 700
gp_dir = ''
gp_rest = ARG0
while (strstrt(gp_rest, '/') > 0) { gp_dir = gp_dir.gp_rest[1:strstrt(gp_rest, '/')]; gp_rest = gp_rest[strstrt(gp_rest, '/') + 1:] }
plot_format = 'png'
if (strlen(ARG1) > 4 && ARG1[strlen(ARG1) - 3:strlen(ARG1)] eq '.pdf') { plot_format = 'pdf' }
if (strlen(ARG1) > 4 && ARG1[strlen(ARG1) - 3:strlen(ARG1)] eq '.svg') { plot_format = 'svg' }
data = ARG2
labels = ARG3
load gp_dir.'style.gp'
set output ARG1
set datafile separator ','
set grid
set title "A held moving load on the infinite string on a Winkler support: the largest deflection under it\n(a mass with its weight P set down at rest, guided at v; the massless force P; analytic solver)" font ',10'
set xlabel 'v / a'
set ylabel '|u(l(t), t)|_{max} / (P / (2 (kT)^{1/2}))'
set xrange [0:2.5]
set yrange [0:8]
set key top right
array L[8]
n = 0
rest = labels
while (strlen(rest) > 0 && n < 8) {
  n = n + 1
  i = strstrt(rest, '|')
  if (i == 0) { L[n] = rest; rest = '' } else { L[n] = rest[1:i - 1]; rest = rest[i + 1:] }
}
set arrow 1 from 1, graph 0 to 1, graph 1 nohead dt 3 lc rgb '#888888'
set samples 1000
steady(x) = x < 1 ? 1 / sqrt(1 - x * x) : NaN
plot steady(x) with lines lw 2 dt 2 lc rgb '#000000' title 'steady state 1/(1 - v^2/a^2)^{1/2}', \
     for [k=1:n] data index k - 1 using 1:2 with linespoints lw 2 pt 7 ps 0.5 title L[k]
set output
