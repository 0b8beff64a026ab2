# toolpath_budget.csv: drawing (1), budget s (2), pen-up / greedy (3); a
# budget of 0 is drawn at 0.03 s on the log axis.
load charts.'/style.gp'
set title "Pen-up travel against the improvement budget (no ink joins)"
set xlabel "Or-opt + 2-opt budget, s (0 drawn at 0.03)"
set ylabel "pen-up travel / greedy's"
set logscale x
drawings = "fig13 random_10k random_100k"
plot for [d in drawings] csv using ($2 > 0 ? $2 : 0.03):(strcol(1) eq d ? $3 : NaN) skip 1 \
     with linespoints pt 7 title d
