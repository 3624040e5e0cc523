MODULE SphereCal
  ! corpus
  CONST robtarget p1:=[[1180.00,-10.00,700.00],[0.707107,0,0.707107,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];
  CONST robtarget p2:=[[1190.00,-10.00,700.00],[0.707107,0,0.707107,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];
  CONST robtarget p3:=[[1200.00,-10.00,700.00],[0.707107,0,0.707107,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];
  CONST robtarget p4:=[[1180.00,-10.00,700.00],[0.5,0.5,0.5,0.5],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];
  CONST robtarget p5:=[[1190.00,-10.00,700.00],[0.5,0.5,0.5,0.5],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];
  CONST robtarget p6:=[[1200.00,-10.00,700.00],[0.5,0.5,0.5,0.5],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];
  PROC main()
    MoveL p1, v100, fine, tool0;
    MoveL p2, v100, fine, tool0;
    MoveL p3, v100, fine, tool0;
    MoveL p4, v100, fine, tool0;
    MoveL p5, v100, fine, tool0;
    MoveL p6, v100, fine, tool0;
  ENDPROC
ENDMODULE
