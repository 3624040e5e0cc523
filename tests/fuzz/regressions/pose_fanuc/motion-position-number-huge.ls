/PROG  SPHERE_CAL
/ATTR
OWNER		= MNEDITOR;
COMMENT		= "Kugel Ø50 – Kalibrierung";
PROG_SIZE	= 1234;
CREATE		= DATE 26-01-15  TIME 10:12:30;
MODIFIED	= DATE 26-01-15  TIME 10:14:02;
FILE_NAME	= ;
VERSION		= 0;
LINE_COUNT	= 7;
MEMORY_SIZE	= 1650;
PROTECT		= READ_WRITE;
TCD:  STACK_SIZE	= 0,
      TASK_PRIORITY	= 50,
      TIME_SLICE	= 0,
      BUSY_LAMP_OFF	= 0,
      ABORT_REQUEST	= 0,
      PAUSE_REQUEST	= 0;
DEFAULT_GROUP	= 1,*,*,*,*;
CONTROL_CODE	= 00000000 00000000;
/MN
   1:  !Messung an der Kugel (ä ö ü) ;
   2:J P[699999999999999999] 100% FINE    ;
   3:  //L P[4] 100mm/sec FINE    ;
   4:L P[1:"start"] 100mm/sec FINE    ;

   5:  WAIT   1.00(sec) ;
   6:C P[3]    
    :  P[1] 100mm/sec FINE    ;
   7:L PR[5] 100mm/sec CNT100    ;
/POS
P[1:"start"]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =  1180.200  mm,	Y =   -10.500  mm,	Z =   700.300  mm,
	W =   180.000 deg,	P =     -.384 deg,	R =    90.000 deg
};
P[2]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'F U T, 0, 0, 1',
	X =   .500  mm,	Y =     0.000  mm,	Z =  1000.000  mm,
	W =     0.000 deg,	P =     0.000 deg,	R =     0.000 deg,
	E1 =   250.000  mm
   GP2:
	UF : 0, UT : 1,
	J1=    90.000 deg
};
P[3]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =  1200.000  mm,	Y =    20.000  mm,	Z =   650.000  mm,
	W =   -90.000 deg,	P =    45.000 deg,	R =  -180.000 deg
};
P[4]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =  1000.000  mm,	Y =     0.000  mm,	Z =   600.000  mm,
	W =   180.000 deg,	P =     0.000 deg,	R =     0.000 deg
};
/END
