# scripts/gp/snapshots.gp — the string at a few times with the point on it (scripts/figures.sh).
# Fixed text; run in the directory of its data. ARG1: the PNG; ARG2: the data's prefix
# (PREFIX-snapshots.csv: blocks of x,u separated by two blank lines; PREFIX-points.csv:
# t,x,u0,in_contact, one row a block); ARG3: the blocks' times, space separated; ARG4: the title.
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {
  set terminal pngcairo size 1100,700 noenhanced
} else {
  set terminal png size 1100,700 noenhanced
}
set output ARG1
set datafile separator ','
set grid
set key outside right top
set title ARG4 noenhanced
set xlabel 'x' noenhanced
set ylabel 'u(x, t)' noenhanced
snap = ARG2.'-snapshots.csv'
pts = ARG2.'-points.csv'
nt = words(ARG3)
plot for [i=0:nt-1] snap index i using 1:2 with lines lw 2 lc i+1 title 't = '.word(ARG3, i+1), \
     for [i=0:nt-1] pts every ::i::i using 2:($4 > 0 ? $3 : NaN) with points pt 7 ps 2 lc i+1 notitle, \
     for [i=0:nt-1] pts every ::i::i using 2:($4 > 0 ? NaN : $3) with points pt 6 ps 2 lw 2 lc i+1 notitle, \
     NaN with points pt 7 ps 2 lc rgb 'black' title 'the point (in contact)', \
     NaN with points pt 6 ps 2 lw 2 lc rgb 'black' title 'the point (free)'
set output
