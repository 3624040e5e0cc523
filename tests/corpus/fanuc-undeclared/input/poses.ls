/PROG  SPHERE_CAL
/ATTR
COMMENT		= "corpus";
LINE_COUNT	= 6;
/MN
   1:L P[1] 100mm/sec FINE    ;
   2:L P[2] 100mm/sec FINE    ;
   3:L P[9] 100mm/sec FINE    ;
   4:L P[4] 100mm/sec FINE    ;
   5:L P[5] 100mm/sec FINE    ;
   6:L P[6] 100mm/sec FINE    ;
/POS
P[1]{
   GP1:
	UF : 0, UT : 0,		CONFIG : 'N U T, 0, 0, 0',
	X =  1180.000  mm,	Y =   -10.000  mm,	Z =   700.000  mm,
	W =   180.000 deg,	P =     0.000 deg,	R =    90.000 deg
};
P[2]{
   GP1:
	UF : 0, UT : 0,		CONFIG : 'N U T, 0, 0, 0',
	X =  1190.000  mm,	Y =   -10.000  mm,	Z =   700.000  mm,
	W =   180.000 deg,	P =     0.000 deg,	R =    90.000 deg
};
P[3]{
   GP1:
	UF : 0, UT : 0,		CONFIG : 'N U T, 0, 0, 0',
	X =  1200.000  mm,	Y =   -10.000  mm,	Z =   700.000  mm,
	W =   180.000 deg,	P =     0.000 deg,	R =    90.000 deg
};
P[4]{
   GP1:
	UF : 0, UT : 0,		CONFIG : 'N U T, 0, 0, 0',
	X =  1180.000  mm,	Y =   -10.000  mm,	Z =   700.000  mm,
	W =   180.000 deg,	P =    20.000 deg,	R =    90.000 deg
};
P[5]{
   GP1:
	UF : 0, UT : 0,		CONFIG : 'N U T, 0, 0, 0',
	X =  1190.000  mm,	Y =   -10.000  mm,	Z =   700.000  mm,
	W =   180.000 deg,	P =    20.000 deg,	R =    90.000 deg
};
P[6]{
   GP1:
	UF : 0, UT : 0,		CONFIG : 'N U T, 0, 0, 0',
	X =  1200.000  mm,	Y =   -10.000  mm,	Z =   700.000  mm,
	W =   180.000 deg,	P =    20.000 deg,	R =    90.000 deg
};
/END
