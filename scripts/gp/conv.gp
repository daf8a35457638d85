# scripts/gp/conv.gp — a convergence plot (scripts/figures.sh). Fixed text; run in the
# directory of its data. ARG1: the PNG; ARG2: the CSV (solver, resolution, status,
# wall_seconds, error, estimate, order_line, reason); ARG3: the solvers; ARG4: their declared
# orders (same order); ARG5: the title; ARG6: the resolution units, in words; ARG7: the
# solvers' colour indexes (the same in every plot).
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
set title ARG5."\n".ARG6 noenhanced font ',10'
set xlabel 'resolution N (--resolution, each solver''s own unit, in the title)' noenhanced
set ylabel 'error against the exact solution, relative' noenhanced
set bmargin 8
ns = words(ARG3)
set key below horizontal maxcols ns font ',10'
plot for [i=1:ns] ARG2 using (strcol(1) eq word(ARG3, i) && $5 > 0 ? $2 : NaN):5 \
       with linespoints lw 2 pt 7 ps 1.2 lc int(word(ARG7, i)) title word(ARG3, i).': error', \
     for [i=1:ns] ARG2 using (strcol(1) eq word(ARG3, i) && $7 > 0 ? $2 : NaN):7 \
       with lines lw 1 dt 2 lc int(word(ARG7, i)) title word(ARG3, i).': order '.word(ARG4, i).' declared (N^-p, /4)', \
     for [i=1:ns] ARG2 using (strcol(1) eq word(ARG3, i) && $6 > 0 ? $2 : NaN):6 \
       with points pt 6 ps 1 lc int(word(ARG7, i)) title word(ARG3, i).': estimate'
set output
