# tessellation.csv: facets/px, ..., total ms (9), max seen err px (10), mean seen err px (11).
load charts.'/style.gp'
set title "Zion mesh at 1600 x 1000: screen error against the pipeline's time"
set xlabel "ingest to topology, ms (facets per pixel 0.25 to 4)"
set ylabel "screen error, px"
set logscale y
plot csv using 9:10 skip 1 with linespoints pt 7 title "max error over seen facets", \
     csv using 9:11 skip 1 with linespoints pt 5 title "mean error over seen facets", \
     csv using 9:10:(sprintf("%s", strcol(1))) skip 1 with labels offset 0,1 notitle
