# scripts/gp/spacetime.gp — a space-time map of u(x, t) (scripts/figures.sh). Fixed text; run in
# the directory of its data. ARG1: the picture (.png, .pdf or .svg: the format); ARG2: the data's prefix (PREFIX-spacetime.csv: x,t,u
# on a regular grid, a blank line between times; PREFIX-fronts.csv: x,t polylines;
# PREFIX-path.csv: index 0 the point's path t,x, index 1 its contacts); ARG3: the title.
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
map = ARG2.'-spacetime.csv'
stats map using 3 nooutput
m = abs(STATS_min) > abs(STATS_max) ? abs(STATS_min) : abs(STATS_max)
m = m > 0 ? m : 1
set cbrange [-m:m]
set palette defined (-1 '#2166ac', -0.5 '#67a9cf', 0 '#f7f7f7', 0.5 '#ef8a62', 1 '#b2182b')
set cblabel 'u(x, t) [L]'
set title ARG3 noenhanced
set xlabel "x [L]     (L, T: the scene's units of length and time)"
set ylabel 't [T]'
set key outside below horizontal
set bmargin 7
set autoscale xfix
set autoscale yfix
plot map using 1:2:3 with image notitle, \
     ARG2.'-fronts.csv' using 1:2 with lines lw 2 dt 2 lc rgb 'black' title 'fronts x = x_0 ± a t (reflected at the ends)', \
     ARG2.'-path.csv' index 0 using 2:1 with lines lw 1 lc rgb '#1a9850' title 'the point l(t)', \
     ARG2.'-path.csv' index 1 using 2:1 with lines lw 4 lc rgb '#1a9850' title 'in contact'
set output
