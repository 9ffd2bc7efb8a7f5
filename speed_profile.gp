set terminal svg size 700,500 dynamic
set output 'speed_profile.svg'
set xlabel 'radius r [m]'
set ylabel 'tangential speed v_θ / (Ω r_m)'
set grid
set key top left noenhanced
set xrange [0:0.25]
set arrow from 0.1383569649678948,graph 0 to 0.1383569649678948,graph 1 nohead dashtype 2
set label 'r_i' at 0.1383569649678948,graph 0.95 offset 0.5,0
set arrow from 0.15495400492472933,graph 0 to 0.15495400492472933,graph 1 nohead dashtype 3
set label 'r_0' at 0.15495400492472933,graph 0.9 offset 0.5,0
plot 0 notitle lc 'gray', 'speed_profile.dat' using 1:2 with points pt 7 title 'DEM, 5 frames', 'speed_profile.dat' using 1:3 with lines title 'the line of z (R² 0.907)'
