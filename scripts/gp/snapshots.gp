# scripts/gp/snapshots.gp — the string at a few times with the point on it (scripts/figures.sh).
# Fixed text; run in the directory of its data. ARG1: the picture (.png, .pdf or .svg: the format); ARG2: the data's prefix
# (PREFIX-snapshots.csv: blocks of x,u separated by two blank lines; PREFIX-points.csv:
# t,x,u0,in_contact, one row a block); ARG3: the blocks' times, space separated; ARG4: the title.
plot_w = 1100
plot_h = 700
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
set grid
set key outside right top
set title ARG4 noenhanced
set xlabel "x [L]     (L, T: the scene's units of length and time)"
set ylabel 'u(x, t) [L]'
snap = ARG2.'-snapshots.csv'
pts = ARG2.'-points.csv'
nt = words(ARG3)
plot for [i=0:nt-1] snap index i using 1:2 with lines lw 2 lt i+1 title 't = '.word(ARG3, i+1).' T', \
     for [i=0:nt-1] pts every ::i::i using 2:($4 > 0 ? $3 : NaN) with points pt 7 ps 2 lt i+1 notitle, \
     for [i=0:nt-1] pts every ::i::i using 2:($4 > 0 ? NaN : $3) with points pt 6 ps 2 lw 2 lt i+1 notitle, \
     NaN with points pt 7 ps 2 lc rgb 'black' title 'the point (in contact)', \
     NaN with points pt 6 ps 2 lw 2 lc rgb 'black' title 'the point (free)'
set output
