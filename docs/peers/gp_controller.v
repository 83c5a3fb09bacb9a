// evolved by tree GP (DEAP gp): 59 nodes, height 15
module gp_controller(input wire [31:0] state, output wire motor);
  assign motor = ((((state[15] | state[14]) ? (state[20] & state[20]) : ~(~(state[25] | state[17]) | state[19])) & state[24]) ^ ~(~(~state[17] | state[14]) | (~(~((~(~(state[25] | state[3]) | state[19]) | state[6]) | state[17]) | ~((~(~state[17] | state[14]) | (~(~((~(~(state[25] | ~(state[13] | ~(state[25] | state[13]))) | state[19]) | state[6]) | state[17]) | ~(state[4] | state[14])) | state[21])) | state[13])) | state[21])));
endmodule
