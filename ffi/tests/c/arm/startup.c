/* Minimal Cortex-M4F start-up for the C-ABI test firmware on QEMU's netduinoplus2: vector table,
 * FPU enable, .data/.bss init, newlib semihosting (rdimon) handles, then exit(main()).
 * A fault ends the run through semihosting with a failure status, so QEMU never hangs. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _stack_top;
extern void initialise_monitor_handles(void);
extern int main(void);

void Reset_Handler(void);
void Fault_Handler(void);

/* Runs before the FPU is on: keep it free of floating-point code (it is: integer copies only). */
void Reset_Handler(void) {
  /* CPACR: full access to CP10/CP11 (the FPU), required before any hard-float instruction. */
  volatile uint32_t *cpacr = (volatile uint32_t *)0xE000ED88u;
  *cpacr |= 0xFu << 20;
  __asm volatile("dsb\n\tisb" ::: "memory");
  for (uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (uint32_t *dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  initialise_monitor_handles();
  exit(main());
}

void Fault_Handler(void) {
  fputs("FAULT: the firmware took an exception (HardFault/NMI/...)\n", stderr);
  exit(3);
}

/* Cortex-M vector table: initial stack pointer, reset, then the system exceptions. */
__attribute__((section(".isr_vector"), used))
static void (*const vectors[16])(void) = {
    (void (*)(void))(&_stack_top), Reset_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, 0, 0, 0, 0, Fault_Handler, Fault_Handler, 0, Fault_Handler,
    Fault_Handler,
};
