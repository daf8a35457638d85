# scripts/gp/wp.gp — a work-precision diagram (scripts/figures.sh). Fixed text; run in the
# directory of its data. ARG1: the picture (.png, .pdf or .svg: the format) to write; ARG2: the CSV (solver, tol, status,
# wall_seconds, error, estimate, ...); ARG3: the solvers, space separated; ARG4: the title;
# ARG5: the reference, in words; ARG6: the solvers' colour indexes (the same in every plot). All strings, shown as text, never read as code.
plot_w = 1100
plot_h = 800
# style.gp beside this file (ARG0's directory): the terminal from ARG1's extension
gp_dir = ''
gp_rest = ARG0
while (strstrt(gp_rest, '/') > 0) { gp_dir = gp_dir.gp_rest[1:strstrt(gp_rest, '/')]; gp_rest = gp_rest[strstrt(gp_rest, '/') + 1:] }
# the format from ARG1's extension, here: `load` clears ARG1..ARG9 inside style.gp
plot_format = 'png'
if (strlen(ARG1) > 4 && ARG1[strlen(ARG1) - 3:strlen(ARG1)] eq '.pdf') { plot_format = 'pdf' }
if (strlen(ARG1) > 4 && ARG1[strlen(ARG1) - 3:strlen(ARG1)] eq '.svg') { plot_format = 'svg' }
load gp_dir.'style.gp'
set output ARG1
set datafile separator ','
set datafile missing 'NaN'
set logscale xy
set format x '10^{%L}'
set format y '10^{%L}'
set grid
set title ARG4."\n".ARG5 noenhanced font ',10'
set xlabel 'solve time, cost.wall\_seconds [s]'
set ylabel 'relative error (dimensionless)'
ns = words(ARG3)
# Per solver one colour and one marker shape: the measured error solid with the shape filled,
# the claimed estimate dashed with the same shape open. The key: a column of errors, one of
# estimates: the key's two columns, under the axes.
# (by the solver's colour index, ARG6: the same shape for a solver in every plot)
filled(i) = word('7 5 9 11 13 15', (int(word(ARG6, i)) - 1) % 6 + 1) + 0
open(i) = filled(i) - 1
set rmargin 6
set bmargin ns + 5
set key below vertical maxrows ns font ',10' width 2
# The data untitled, the key from keyentry: a solver without a point keeps its place in it.
plot for [i=1:ns] ARG2 using (strcol(1) eq word(ARG3, i) && $5 > 0 ? $4 : NaN):5 \
       with linespoints lw 2 dt 1 pt filled(i) ps 1.3 lc int(word(ARG6, i)) notitle, \
     for [i=1:ns] ARG2 using (strcol(1) eq word(ARG3, i) && $6 > 0 ? $4 : NaN):6 \
       with linespoints lw 1.5 dt 2 pt open(i) ps 1.3 lc int(word(ARG6, i)) notitle, \
     for [i=1:ns] keyentry with linespoints lw 2 dt 1 pt filled(i) ps 1.3 lc int(word(ARG6, i)) \
       title word(ARG3, i).': error (measured)', \
     for [i=1:ns] keyentry with linespoints lw 1.5 dt 2 pt open(i) ps 1.3 lc int(word(ARG6, i)) \
       title word(ARG3, i).': estimate (claimed)'
set output
