/* Arm MPS2-AN386 as QEMU emulates it (Cortex-M4F): 4 MiB SSRAM1 at 0x0 serves as code memory,
   4 MiB SSRAM2/3 at 0x20000000 as data memory. The real board's FPGA image has the same map. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
