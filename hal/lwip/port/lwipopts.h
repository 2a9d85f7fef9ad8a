/* lwIP options of lieact's boards (hal/lwip): NO_SYS (no threads), IPv4 with ARP, ICMP echo
   and UDP only, static pools and lwIP's own static heap: nothing calls malloc (the boards'
   no_heap link guard holds). Full-size frames (the production MXT images run hal/ipv4 instead). */
#ifndef LIEACT_LWIPOPTS_H
#define LIEACT_LWIPOPTS_H

#define NO_SYS 1
#define SYS_LIGHTWEIGHT_PROT 0
#define LWIP_TIMERS 1
#define LWIP_SOCKET 0
#define LWIP_NETCONN 0
#define LWIP_SINGLE_NETIF 1

#define LWIP_IPV4 1
#define LWIP_IPV6 0
#define LWIP_ARP 1
#define LWIP_ETHERNET 1
#define LWIP_ICMP 1
#define LWIP_UDP 1
#define LWIP_TCP 0
#define LWIP_RAW 0
#define LWIP_DHCP 0
#define LWIP_AUTOIP 0
#define LWIP_IGMP 0
#define LWIP_DNS 0
#define IP_REASSEMBLY 0
#define IP_FRAG 0

#define MEM_LIBC_MALLOC 0
#define MEMP_MEM_MALLOC 0
#define MEM_ALIGNMENT 4

/* Full-size frames (the board tests, the controller image's link=udp). The production MXT images
   run the smaller hal/ipv4 stack instead (docs/mxt.md). */
#define ARP_TABLE_SIZE 4
#define MEM_SIZE 6144
#define MEMP_NUM_PBUF 8
#define MEMP_NUM_UDP_PCB 2
#define MEMP_NUM_ARP_QUEUE 4
#define ARP_QUEUEING 1
#define PBUF_POOL_SIZE 8
#define PBUF_POOL_BUFSIZE 1536

#define LWIP_STATS 0
#define LWIP_NETIF_STATUS_CALLBACK 0
#define LWIP_NETIF_LINK_CALLBACK 0
#define LWIP_NETIF_LOOPBACK 0
#define LWIP_CHECKSUM_ON_COPY 0
#define ETH_PAD_SIZE 0

#endif
