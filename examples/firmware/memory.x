/* QEMU's mps2-an500 (Cortex-M7): 4 MiB of ZBT SSRAM1 at 0 for the code, 4 MiB of SSRAM2/3 for data. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM : ORIGIN = 0x20000000, LENGTH = 4M
}
