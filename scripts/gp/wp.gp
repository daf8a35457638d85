# scripts/gp/wp.gp — a work-precision diagram (scripts/figures.sh). Fixed text; run in the
# directory of its data. ARG1: the PNG to write; ARG2: the CSV (solver, tol, status,
# wall_seconds, error, estimate, ...); ARG3: the solvers, space separated; ARG4: the title;
# ARG5: the reference, in words; ARG6: the solvers' colour indexes (the same in every plot). All strings, shown as text, never read as code.
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {
  set terminal pngcairo size 1100,800 noenhanced
} else {
  set terminal png size 1100,800 noenhanced
}
set output ARG1
set datafile separator ','
set datafile missing 'NaN'
set logscale xy
set format x '%.0e'
set format y '%.0e'
set grid
set title ARG4."\n".ARG5 noenhanced font ',10'
set xlabel 'solve time, cost.wall_seconds (s)' noenhanced
set ylabel 'error (solid, measured) and estimate (dashed, claimed), relative' noenhanced
set bmargin 8
ns = words(ARG3)
set key below horizontal maxcols ns font ',10'
plot for [i=1:ns] ARG2 using (strcol(1) eq word(ARG3, i) && $5 > 0 ? $4 : NaN):5 \
       with linespoints lw 2 pt 7 ps 1.2 lc int(word(ARG6, i)) title word(ARG3, i).': error', \
     for [i=1:ns] ARG2 using (strcol(1) eq word(ARG3, i) && $6 > 0 ? $4 : NaN):6 \
       with linespoints lw 1 dt 2 pt 6 ps 1.2 lc int(word(ARG6, i)) title word(ARG3, i).': estimate'
set output
