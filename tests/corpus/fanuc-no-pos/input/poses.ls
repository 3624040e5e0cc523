/PROG  SPHERE_CAL
/ATTR
COMMENT		= "corpus";
LINE_COUNT	= 6;
/MN
   1:L P[1] 100mm/sec FINE    ;
   2:L P[2] 100mm/sec FINE    ;
   3:L P[3] 100mm/sec FINE    ;
   4:L P[4] 100mm/sec FINE    ;
   5:L P[5] 100mm/sec FINE    ;
   6:L P[6] 100mm/sec FINE    ;
