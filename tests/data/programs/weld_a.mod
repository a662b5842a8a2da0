%%%
  VERSION:1
  LANGUAGE:ENGLISH
%%%

MODULE Weld_A
    !***********************************************************
    ! Fixture A, seam 1 (generated offline, 2024-03-11)
    ! robtarget: [[x,y,z],[q1,q2,q3,q4],[cf1,cf4,cf6,cfx],[eax]]
    !***********************************************************
    PERS tooldata tTorch:=[TRUE,[[0,0,350],[0.965926,0,0.258819,0]],[2.5,[0,0,120],[1,0,0,0],0,0,0]];
    TASK PERS wobjdata wobjFixtureA:=[FALSE,TRUE,"",[[0,0,0],[1,0,0,0]],[[0,0,0],[1,0,0,0]]];
    CONST robtarget pApproach:=[[1250.00,-300.50,980.25],[0,0.707107,0.707107,0],[-1,0,-1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST robtarget pSeamStart:=[[1320.00,-250.00,640.00],[0.0493,0.7054,0.7054,-0.0493],[-1,-1,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    LOCAL CONST robtarget pSeamEnd := [[1360,-150,640],[0.04932,0.70539,0.70539,-0.04932],[-1,-1,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    PERS robtarget pWeave{2}:=[[[1330.5,-230.25,641.125],[0,0.707107,0.707107,0],[-1,0,-1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]],
        [[1350.5,-180.25,641.125],[0,0.707107,0.707107,0],[-1,0,-1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]]];
    VAR robtarget pRetract;
    CONST jointtarget jHome:=[[0,0,0,0,30,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
    CONST string sSeam:="seam [1] of A";

    PROC main()
        MoveAbsJ jHome\NoEOffs, v1000, fine, tTorch;
        MoveJ pApproach, v1000, z50, tTorch\WObj:=wobj0;
        MoveL pSeamStart, v200, fine, tTorch;
        ! weave points, then the end of the seam
        MoveL pWeave{1}, v20, z1, tTorch;
        MoveL pWeave{2}, v20, z1, tTorch;
        MoveL pSeamEnd, v20, fine, tTorch;
        pRetract := Offs(pSeamEnd, 0, 0, 100);
        MoveL pRetract, v500, z10, tTorch;
        MoveL [[1100,0,1200],[0,0.382683,0.92388,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]], v1000, z50, tTorch;
        MoveAbsJ jHome\NoEOffs, v1000, fine, tTorch;
    ENDPROC
ENDMODULE
