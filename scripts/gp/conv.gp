# scripts/gp/conv.gp — a convergence plot (scripts/figures.sh). Fixed text; run in the
# directory of its data. ARG1: the PNG; ARG2: the CSV (solver, resolution, status,
# wall_seconds, error, estimate, order_line, reason); ARG3: the solvers; ARG4: their declared
# orders (same order); ARG5: the title; ARG6: the resolution units, in words.
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {
  set terminal pngcairo size 1100,800 noenhanced
} else {
  set terminal png size 1100,800 noenhanced
}
set output ARG1
set datafile separator ','
set datafile missing 'NaN'
set logscale xy
set format y '%.0e'
set grid
set key outside right top
set title ARG5 noenhanced
set xlabel 'resolution N (--resolution, each solver''s own unit: see below)' noenhanced
set ylabel 'error against the exact solution, relative' noenhanced
set label 1 ARG6 at screen 0.01, screen 0.015 font ',8' noenhanced
set bmargin 6
ns = words(ARG3)
plot for [i=1:ns] ARG2 using (strcol(1) eq word(ARG3, i) && $5 > 0 ? $2 : NaN):5 \
       with linespoints lw 2 pt 7 ps 1.2 lc i title word(ARG3, i).': error', \
     for [i=1:ns] ARG2 using (strcol(1) eq word(ARG3, i) && $7 > 0 ? $2 : NaN):7 \
       with lines lw 1 dt 2 lc i title word(ARG3, i).': declared order '.word(ARG4, i).' (N^-p, a quarter below)', \
     for [i=1:ns] ARG2 using (strcol(1) eq word(ARG3, i) && $6 > 0 ? $2 : NaN):6 \
       with points pt 6 ps 1 lc i title word(ARG3, i).': estimate'
set output
