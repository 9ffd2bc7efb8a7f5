set terminal svg size 800,500 dynamic
set output 'spectra.svg'
set logscale xy
set format x '10^{%L}'
set format y '10^{%L}'
set xlabel 'energy per collision [J]'
set ylabel 'total power per bin per tonne of balls [W/t]'
set key outside right
set grid
plot 'spectra.dat' index 0 using 1:2 with linespoints title 'drum 15 rpm' noenhanced
