# toolpath_budget.csv: drawing (1), order passes (2), pen-up / greedy (3); 0
# passes is drawn at 0.5 on the log axis.
load charts.'/style.gp'
set title "Pen-up travel against the improvement's work bound (no ink joins)"
set xlabel "Or-opt + 2-opt looks per path, toolpath --order-passes (0 drawn at 0.5)"
set ylabel "pen-up travel / greedy's"
set logscale x
drawings = "fig13 random_10k random_100k"
plot for [d in drawings] csv using ($2 > 0 ? $2 : 0.5):(strcol(1) eq d ? $3 : NaN) skip 1 \
     with linespoints pt 7 title d
