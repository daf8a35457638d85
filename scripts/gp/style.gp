# scripts/gp/style.gp — the one style of every picture: the terminal (PNG, PDF or SVG), the
# font, enhanced text in UTF-8, line widths and the colours (Okabe-Ito, colour-blind safe). The
# CLI's plots (app/plots.cpp) embed this text at build time; scripts/gp/*.gp load it. Fixed
# text: it reads plot_w, plot_h (the size in pixels of the PNG; PDF at 100 px an inch, SVG in
# px) and plot_format ('png', 'pdf' or 'svg'; if undefined, taken from ARG1's extension).
# Enhanced text is for our own labels; a string that came from the user is set `noenhanced`
# where it is used, so that it shows as typed.
if (!exists('plot_format')) {
  plot_format = 'png'
  if (strlen(ARG1) > 4 && ARG1[strlen(ARG1) - 3:strlen(ARG1)] eq '.pdf') { plot_format = 'pdf' }
  if (strlen(ARG1) > 4 && ARG1[strlen(ARG1) - 3:strlen(ARG1)] eq '.svg') { plot_format = 'svg' }
}
set encoding utf8
if (plot_format eq 'pdf') {
  set terminal pdfcairo enhanced color font 'DejaVu Sans,10' size (plot_w / 100.0), (plot_h / 100.0) linewidth 1
} else {
  if (plot_format eq 'svg') {
    set terminal svg enhanced font 'DejaVu Sans,13' size plot_w, plot_h background rgb 'white' linewidth 1
  } else {
    if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {
      set terminal pngcairo enhanced font 'DejaVu Sans,11' size plot_w, plot_h linewidth 1
    } else {
      set terminal png enhanced size plot_w, plot_h
    }
  }
}
set termoption enhanced
set linetype 1 lc rgb '#0072B2' lw 2 pt 7 ps 1.1 dt solid
set linetype 2 lc rgb '#D55E00' lw 2 pt 5 ps 1.1 dt solid
set linetype 3 lc rgb '#009E73' lw 2 pt 9 ps 1.3 dt solid
set linetype 4 lc rgb '#CC79A7' lw 2 pt 11 ps 1.3 dt solid
set linetype 5 lc rgb '#E69F00' lw 2 pt 13 ps 1.3 dt solid
set linetype 6 lc rgb '#56B4E9' lw 2 pt 15 ps 1.3 dt solid
set linetype 7 lc rgb '#000000' lw 2 pt 3 ps 1.1 dt solid
set linetype 8 lc rgb '#999999' lw 2 pt 2 ps 1.1 dt solid
set linetype cycle 8
set border lw 1.2
set grid lt 0 lw 1 lc rgb '#c8c8c8'
set key opaque box lc rgb '#b0b0b0' samplen 2.5 spacing 1.15
set tics out nomirror
set palette defined (0 '#440154', 0.25 '#3b528b', 0.5 '#21918c', 0.75 '#5ec962', 1 '#fde725')
