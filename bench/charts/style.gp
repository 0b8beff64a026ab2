# The look every bench chart shares; each chart script loads it. The bench
# sets csv (the table's CSV) and png (where to draw) with gnuplot -e.
set terminal pngcairo size 900,560 font "Sans,11" noenhanced
set output png
set datafile separator comma
set key top right box opaque
set grid
set border 3
set tics nomirror
