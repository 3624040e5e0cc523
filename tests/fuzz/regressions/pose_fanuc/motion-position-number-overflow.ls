/PROG  SPHERE_CAL
/ATT.000 deg,	P =    20.000 deL P[4] 100mm/sec FINE:L P[1] 100mm deg/sec FINH    ;
   2:L P[2] 100mmsec FINE    ;
   3:L P[3ENT		;
/MN
   1:L P[1] 100mm/sec m/sec FINE    ;
   0:L P[5] 100mm/sec FINE    ;
   6:L P[699999999999999999] 100mm/sec FINE    ;
/POS
P[1]{
   GP1:
	UF : 0, UT : 0,		CONFIG : 'N U T, 0, 0, 0',
	X =  1180.000  mm,	Y =   -10.000  mm,	Z =   700.000  mm,
	W =   180.000 deg,	P =     0.000 deg,	R =    90.000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000 deg
};
P[2]{
   GP1:
	UF : 0, UT : 0,		CONFIG : 'N U T, 0, 0, 0',
	X =  1190.000  mm,	Y =   -10.000  mm,	Z =   700.000  mm,
	W =   180.000 deg,ooooo=   180.000 deg,	P =    20.000 deg,	R =    90.000 deg
};
/END
