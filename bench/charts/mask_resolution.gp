# mask_resolution.csv: supersample (1), mask ms (2), visibility ms (3), ...,
# differing from 4x mm (5). The 4x row differs by nothing and is left out.
load charts.'/style.gp'
set title "Figure 13: visibility against the mask's time"
set xlabel "mask + visibility, ms"
set ylabel "stroke length differing from the 4x mask, mm"
set logscale y
plot csv using ($2 + $3):($5 > 0 ? $5 : NaN) skip 1 with linespoints pt 7 title "1x and 2x", \
     csv using ($2 + $3):($5 > 0 ? $5 : NaN):1 skip 1 with labels offset 0,1 notitle
