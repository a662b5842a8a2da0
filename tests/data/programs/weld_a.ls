/PROG  WELD_A
/ATTR
OWNER		= MNEDITOR;
COMMENT		= "Fixture A seam 1";
PROG_SIZE	= 1024;
CREATE		= DATE 24-03-11  TIME 09:12:30;
MODIFIED	= DATE 24-03-11  TIME 09:30:02;
FILE_NAME	= ;
VERSION		= 0;
LINE_COUNT	= 9;
MEMORY_SIZE	= 1460;
PROTECT		= READ_WRITE;
TCD:  STACK_SIZE	= 0,
      TASK_PRIORITY	= 50,
      TIME_SLICE	= 0,
      BUSY_LAMP_OFF	= 0,
      ABORT_REQUEST	= 0,
      PAUSE_REQUEST	= 0;
DEFAULT_GROUP	= 1,*,*,*,*;
CONTROL_CODE	= 00000000 00000000;
/APPL
/MN
   1:  UFRAME_NUM=2 ;
   2:  UTOOL_NUM=1 ;
   3:J P[1:HOME] 100% FINE    ;
   4:J P[2:APPROACH] 80% CNT100    ;
   5:L P[3:SEAM START] 200mm/sec FINE    ;
   6:  ! weld ;
   7:L P[4] 12mm/sec CNT50    ;
   8:L P[5:SEAM END] 12mm/sec FINE    ;
   9:J P[1:HOME] 100% FINE    ;
/POS
P[1:"HOME"]{
   GP1:
	UF : 2, UT : 1,	
	J1=     0.000 deg,	J2=     0.000 deg,	J3=     0.000 deg,
	J4=     0.000 deg,	J5=   -90.000 deg,	J6=     0.000 deg
};
P[2:"APPROACH"]{
   GP1:
	UF : 2, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   250.000  mm,	Y =  -300.500  mm,	Z =   380.250  mm,
	W =   180.000 deg,	P =     0.000 deg,	R =    90.000 deg
};
P[3:"SEAM START"]{
   GP1:
	UF : 2, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   320.000  mm,	Y =  -250.000  mm,	Z =    40.000  mm,
	W =  -165.000 deg,	P =     0.000 deg,	R =    90.000 deg
};
P[4]{
   GP1:
	UF : 2, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   340.000  mm,	Y =  -200.000  mm,	Z =    40.000  mm,
	W =  -165.000 deg,	P =     2.500 deg,	R =    90.000 deg,
	E1=   150.000  mm
};
P[5:"SEAM END"]{
   GP1:
	UF : 2, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   360.000  mm,	Y =  -150.000  mm,	Z =    40.000  mm,
	W =  -165.000 deg,	P =     0.000 deg,	R =    90.000 deg
   GP2:
	UF : 2, UT : 1,
	J1=    45.000 deg,	J2=     0.000 deg
};
/END
